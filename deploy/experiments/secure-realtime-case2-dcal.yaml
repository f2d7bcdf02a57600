# Secured realtime example: realtime-case2-dcal.yaml with DDS Security on the control domain
# (authentication, access control, encryption; docs/DDS.md "DDS Security"). The launcher makes the
# PKI on first use (deploy/security/make-pki.sh into security/ of the build tree) and gives every
# participant its own identity: only the plant may publish joint_state, only the controller
# torque_command, only the planner the table, only the launcher experiment control.
#   dcalnet launch deploy/experiments/secure-realtime-case2-dcal.yaml
name: secure-realtime-case2-dcal
scenario: ../scenarios/case2.yaml
law: dcal
mode: realtime
backend: cyclone
security:
  control: true            # the control domain: every participant authenticated, every sample encrypted
  telemetry: false         # telemetry (truth, estimates, heartbeats) stays plain: tools join it freely
controller:
  hold_periods: 5          # hold the last torque 5 ms without a new state, then damp
  damping: 5.0
  state_deadline_s: 0.005
plant:
  max_command_age_steps: 20
  safe_hold_after: 50
  safe_hold_damping: 20.0
processes:
  controller: {restart: true, max_restarts: 3}   # a crashed controller is restarted: the loop resumes
