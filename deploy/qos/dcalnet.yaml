# dcalnet's QoS profiles (format and vendor mapping: common/dds/qos.hpp). Every profile sets every
# key; both backends apply them identically. Writers and readers of a topic use the same profile.
# Durations in seconds; 0 = infinite for deadline_s and liveliness_lease_s; -1 = unlimited limits.
profiles:
  # Plant -> controller joint state, 1 kHz. Reliable keep-last-1: a lost sample is repaired only
  # until a newer one exists (a stale state is worth nothing to the control law); the writer never
  # blocks. Deadline 5 ms = 5 control periods: a stalled plant raises deadline-missed events.
  control_state:
    reliability: reliable
    max_blocking_time_s: 0.001
    durability: volatile
    history: keep_last
    history_depth: 1
    deadline_s: 0.005
    liveliness: automatic
    liveliness_lease_s: 0
    latency_budget_s: 0
    max_samples: -1
    max_instances: -1
    max_samples_per_instance: -1

  # Controller -> plant torque, 1 kHz; same reasoning as control_state.
  control_command:
    reliability: reliable
    max_blocking_time_s: 0.001
    durability: volatile
    history: keep_last
    history_depth: 1
    deadline_s: 0.005
    liveliness: automatic
    liveliness_lease_s: 0
    latency_budget_s: 0
    max_samples: -1
    max_instances: -1
    max_samples_per_instance: -1

  # A whole DCAL table (TableChunkMsg), written once and read by readers that may start later
  # (tools, tests; the services stream it with table_window below): reliable, transient-local, keep-all so nothing is ever overwritten. One instance
  # per table_id, chunks delivered in write order. Limits: 8192 chunks per table (the 60 s case
  # iii table, 60 000 rows, is 120 chunks of 500 rows; 8192 allows chunks down to 8 rows), 4
  # tables alive at once (max_samples = 4 x 8192, as Fast DDS requires). max_blocking_time 5 s: a writer outrunning a slow reader waits for
  # acknowledgements rather than failing.
  table:
    reliability: reliable
    max_blocking_time_s: 5.0
    durability: transient_local
    history: keep_all
    history_depth: 1
    deadline_s: 0
    liveliness: automatic
    liveliness_lease_s: 0
    latency_budget_s: 0
    max_samples: 32768
    max_instances: 4
    max_samples_per_instance: 8192

  # The streamed DCAL table the services use (loop/table_stream.hpp): reliable, transient-local,
  # keep-last 32 chunks per table. The planner writes at most 30 chunks (30 s of rows at 1000 rows
  # a chunk) ahead of the controller, so the history always holds the window a late or restarted
  # controller needs, from one chunk behind the current step to the look-ahead, whatever the run's
  # length (a 1 h table kept whole would be 350 MB of history). 4 tables alive at once.
  table_window:
    reliability: reliable
    max_blocking_time_s: 5.0
    durability: transient_local
    history: keep_last
    history_depth: 32
    deadline_s: 0
    liveliness: automatic
    liveliness_lease_s: 0
    latency_budget_s: 0
    max_samples: 128
    max_instances: 4
    max_samples_per_instance: 32

  # Controller -> monitor parameter estimates Θ̂ (up to 1 kHz). Reliable with a 1 s deep history so
  # a monitor that stalls briefly still records every sample; a full history drops the oldest
  # rather than blocking the controller.
  estimate:
    reliability: reliable
    max_blocking_time_s: 0.001
    durability: volatile
    history: keep_last
    history_depth: 1000
    deadline_s: 0
    liveliness: automatic
    liveliness_lease_s: 0
    latency_budget_s: 0
    max_samples: -1
    max_instances: -1
    max_samples_per_instance: -1

  # Plant -> monitor true Θ(t) and state: as estimate.
  truth:
    reliability: reliable
    max_blocking_time_s: 0.001
    durability: volatile
    history: keep_last
    history_depth: 1000
    deadline_s: 0
    liveliness: automatic
    liveliness_lease_s: 0
    latency_budget_s: 0
    max_samples: -1
    max_instances: -1
    max_samples_per_instance: -1

  # Periodic link statistics: best effort, a lost report is superseded by the next one.
  telemetry:
    reliability: best_effort
    max_blocking_time_s: 0.001
    durability: volatile
    history: keep_last
    history_depth: 16
    deadline_s: 0
    liveliness: automatic
    liveliness_lease_s: 0
    latency_budget_s: 0
    max_samples: -1
    max_instances: -1
    max_samples_per_instance: -1

  # Adaptation status and alarms: reliable; transient-local keep-last-8 per robot so a monitor
  # started late sees the current status and the latest alarms.
  status:
    reliability: reliable
    max_blocking_time_s: 0.01
    durability: transient_local
    history: keep_last
    history_depth: 8
    deadline_s: 0
    liveliness: automatic
    liveliness_lease_s: 0
    latency_budget_s: 0
    max_samples: -1
    max_instances: -1
    max_samples_per_instance: -1

  # Service heartbeats (one instance per service). Liveliness MANUAL_BY_TOPIC with a 1 s lease:
  # only a write asserts it, so a service whose main loop hangs (not only one that dies) goes
  # not-alive at the readers (LivelinessChanged) and LivelinessLost at its own writer. Services
  # beat every 100-250 ms. Transient-local keep-last-1: a late monitor sees every service's state.
  heartbeat:
    reliability: reliable
    max_blocking_time_s: 0.01
    durability: transient_local
    history: keep_last
    history_depth: 1
    deadline_s: 0
    liveliness: manual_by_topic
    liveliness_lease_s: 1.0
    latency_budget_s: 0
    max_samples: -1
    max_instances: -1
    max_samples_per_instance: -1

  # Orchestrator -> services: start/stop/abort per experiment id. Reliable, transient-local
  # keep-last-1 per experiment so a service that joins after the command still gets it.
  experiment_control:
    reliability: reliable
    max_blocking_time_s: 0.1
    durability: transient_local
    history: keep_last
    history_depth: 1
    deadline_s: 0
    liveliness: automatic
    liveliness_lease_s: 0
    latency_budget_s: 0
    max_samples: -1
    max_instances: -1
    max_samples_per_instance: -1
