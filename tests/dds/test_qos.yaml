# QoS profiles used only by tests/dds (the system's profiles are deploy/qos/dcalnet.yaml).
profiles:
  # Every sample reaches a reader whenever it joins: the cross-process round trips use it.
  roundtrip:
    reliability: reliable
    max_blocking_time_s: 5.0
    durability: transient_local
    history: keep_all
    history_depth: 1
    deadline_s: 0
    liveliness: automatic
    liveliness_lease_s: 0
    latency_budget_s: 0
    max_samples: -1
    max_instances: -1
    max_samples_per_instance: -1

  # The two halves of the incompatible-QoS test (best-effort offered, reliable requested).
  best_effort:
    reliability: best_effort
    max_blocking_time_s: 0.1
    durability: volatile
    history: keep_last
    history_depth: 10
    deadline_s: 0
    liveliness: automatic
    liveliness_lease_s: 0
    latency_budget_s: 0
    max_samples: -1
    max_instances: -1
    max_samples_per_instance: -1
  reliable:
    reliability: reliable
    max_blocking_time_s: 0.1
    durability: volatile
    history: keep_last
    history_depth: 10
    deadline_s: 0
    liveliness: automatic
    liveliness_lease_s: 0
    latency_budget_s: 0
    max_samples: -1
    max_instances: -1
    max_samples_per_instance: -1

  # Status events: a 20 ms deadline and a 200 ms manual-by-topic lease, short enough to expire in
  # a test, long enough not to expire while the test still writes.
  short_deadline:
    reliability: reliable
    max_blocking_time_s: 0.1
    durability: volatile
    history: keep_last
    history_depth: 10
    deadline_s: 0.02
    liveliness: automatic
    liveliness_lease_s: 0
    latency_budget_s: 0
    max_samples: -1
    max_instances: -1
    max_samples_per_instance: -1
  short_lease:
    reliability: reliable
    max_blocking_time_s: 0.1
    durability: volatile
    history: keep_last
    history_depth: 10
    deadline_s: 0
    liveliness: manual_by_topic
    liveliness_lease_s: 0.2
    latency_budget_s: 0
    max_samples: -1
    max_instances: -1
    max_samples_per_instance: -1

  # Non-default values in every field, for the read-back test (limits consistent with the depth).
  odd_values:
    reliability: best_effort
    max_blocking_time_s: 0.123456789
    durability: transient_local
    history: keep_last
    history_depth: 7
    deadline_s: 0.25
    liveliness: manual_by_participant
    liveliness_lease_s: 3.5
    latency_budget_s: 0.002
    max_samples: 1000
    max_instances: 10
    max_samples_per_instance: 100
