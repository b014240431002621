# The example part: a simulated 1-D axis in the MCA2 tradition.
# planner (20 Hz loop)  waypoints --target--> (mailbox) --> axis (1 kHz loop)
#   axis: trajectory -> servo { pid -> plant -> pid }
part: axis

loops:
  plan:  {period: 50ms, priority: 10}
  servo: {period: 1ms, priority: 30}

groups:
  planner:
    loop: plan
    modules:
      waypoints: {type: control.Waypoints, params: {targets: "0.0, 0.5, -0.3, 0.2", dwell: 1.5}}

  axis:
    loop: servo
    modules:
      trajectory: {type: control.Trajectory, params: {max_velocity: 1.0, max_acceleration: 4.0}}
      servo:                                  # a nested group with its own interface
        ci: [position, velocity]
        so: [position, velocity]
        modules:
          pid:   {type: control.Pid, params: {kp: 900, ki: 200, kd: 60, output_limit: 60}}
          plant: {type: sim.Axis1D, params: {mass: 1.0, damping: 2.0}}
        edges:
          - self.ci -> pid.ci                 # setpoint, setpoint_rate
          - plant.so -> pid.si                # sense edge: plant before pid in the sense phase
          - pid.co.output -> plant.ci.force   # control edge: pid before plant in the control phase
          - plant.so -> self.so
    edges:
      - "trajectory.co[position, velocity] -> servo.ci"

edges:
  - planner.waypoints.co.target -> axis.trajectory.ci.target   # cross-loop: through a mailbox
