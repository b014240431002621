# A slow planner (20 Hz) and a fast follower (1 kHz) in two loops, connected by an edge
# that crosses loops. The framework puts a lock-free mailbox on that edge (README.md).
#
#   plan loop, 50 ms:   planner { waypoints }
#                                     | target        (mailbox)
#   follow loop, 1 ms:  follower { trajectory -> pid -> axis }
part: two_loops

loops:
  plan:   {period: 50ms, priority: 10}
  follow: {period: 1ms,  priority: 30}   # SCHED_FIFO priorities, used with --realtime

groups:
  planner:
    loop: plan
    modules:
      # The plan: go to 0.4, after 1 s to -0.2, then stay there.
      waypoints: {type: control.Waypoints, params: {targets: "0.4, -0.2", dwell: 1.0, mode: hold}}

  follower:
    loop: follow
    modules:
      # A smooth setpoint profile toward the target, a PID controller and a simulated axis
      # (a 1 kg mass with damping): existing types of modules/control and modules/sim.
      trajectory: {type: control.Trajectory, params: {max_velocity: 1.0, max_acceleration: 4.0}}
      pid:        {type: control.Pid, params: {kp: 900, ki: 200, kd: 60, output_limit: 60}}
      axis:       {type: sim.Axis1D, params: {mass: 1.0, damping: 2.0}}
    edges:
      - "trajectory.co[position, velocity] -> pid.ci"   # control edge: trajectory before pid
      - axis.so -> pid.si                              # measured position and velocity
      - pid.co.output -> axis.ci.force                 # control edge: pid before the axis

edges:                                                 # between groups: full paths
  - planner.waypoints.co.target -> follower.trajectory.ci.target   # crosses loops: a mailbox
