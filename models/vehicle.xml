<!--
  odobench vehicle: a passenger-car-sized chassis with four individually steerable (±90°) wheel
  modules. Parameters, their provenance and how the model was checked: models/README.md.
  The chassis origin is the vehicle's centre of gravity (COG) in x and y: the chassis inertial
  offset below compensates the asymmetric wheel modules (front 1.25 m, rear 1.45 m).
-->
<mujoco model="odobench_vehicle">
  <compiler angle="radian" autolimits="true"/>

  <option timestep="0.005" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <default>
    <default class="vehicle">
      <default class="module">
        <!-- The steering module (knuckle) hangs under the chassis; its hinge is vertical. -->
        <joint type="hinge" axis="0 0 1" range="-1.5707963267948966 1.5707963267948966"
               damping="5" armature="0.5" frictionloss="0"/>
        <geom type="cylinder" size="0.06 0.12" contype="0" conaffinity="0" group="2"
              rgba="0.45 0.45 0.5 1" mass="12"/>
        <position kp="600" kv="60" ctrlrange="-1.5707963267948966 1.5707963267948966"
                  forcerange="-1500 1500"/>
      </default>
      <default class="wheel">
        <joint type="hinge" axis="0 1 0" damping="0.5" armature="0.2"/>
        <default class="tyre">
          <!-- Contact geom: a sphere of the tyre radius. Cylinders chatter when they steer;
               a sphere rolls cleanly, gives one contact point under the steering axis, and
               plane-sphere collision is analytic. condim 1 (priority over the floor): MuJoCo
               supplies the normal force only; the horizontal tyre force is sim/tyre.py's,
               with the tyre_* numerics below. -->
          <geom type="sphere" size="0.32" mass="23" condim="1" priority="1" solref="0.02 1"
                solimp="0.9 0.95 0.001" group="3" rgba="0.1 0.1 0.1 0.3"/>
        </default>
        <default class="tyre_visual">
          <geom type="cylinder" size="0.32 0.1" euler="1.5707963267948966 0 0" contype="0"
                conaffinity="0" group="2" mass="0" rgba="0.12 0.12 0.12 1"/>
        </default>
        <velocity kv="1500" ctrlrange="-15 15" forcerange="-800 800"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="chassis" pos="0 0 0.55" childclass="vehicle">
      <freejoint name="chassis"/>
      <!-- 1400 kg body, COG 0.55 m above ground; x offset 0.01 m puts the COG of the whole
           vehicle (body + 4 x 35 kg modules at mean x = -0.10 m) at the chassis origin. -->
      <inertial pos="0.01 0 0" mass="1400" diaginertia="480 2150 2450"/>
      <geom name="body" type="box" size="2.25 0.9 0.35" pos="0.01 0 0.2" contype="1"
            conaffinity="1" rgba="0.2 0.45 0.75 1"/>
      <site name="imu" pos="0 0 0" size="0.05" rgba="1 0.2 0.2 1"/>

      <body name="FL_module" pos="1.25 0.8 -0.23">
        <joint name="FL_steer" class="module"/>
        <geom name="FL_knuckle" class="module"/>
        <site name="FL_contact" pos="0 0 -0.32" size="0.02"/>
        <body name="FL_wheel">
          <joint name="FL_drive" class="wheel"/>
          <geom name="FL_tyre" class="tyre"/>
          <geom name="FL_tyre_visual" class="tyre_visual"/>
          <site name="FL_load" size="0.35" group="4" rgba="0 0 0 0"/>
        </body>
      </body>
      <body name="FR_module" pos="1.25 -0.8 -0.23">
        <joint name="FR_steer" class="module"/>
        <geom name="FR_knuckle" class="module"/>
        <site name="FR_contact" pos="0 0 -0.32" size="0.02"/>
        <body name="FR_wheel">
          <joint name="FR_drive" class="wheel"/>
          <geom name="FR_tyre" class="tyre"/>
          <geom name="FR_tyre_visual" class="tyre_visual"/>
          <site name="FR_load" size="0.35" group="4" rgba="0 0 0 0"/>
        </body>
      </body>
      <body name="RL_module" pos="-1.45 0.8 -0.23">
        <joint name="RL_steer" class="module"/>
        <geom name="RL_knuckle" class="module"/>
        <site name="RL_contact" pos="0 0 -0.32" size="0.02"/>
        <body name="RL_wheel">
          <joint name="RL_drive" class="wheel"/>
          <geom name="RL_tyre" class="tyre"/>
          <geom name="RL_tyre_visual" class="tyre_visual"/>
          <site name="RL_load" size="0.35" group="4" rgba="0 0 0 0"/>
        </body>
      </body>
      <body name="RR_module" pos="-1.45 -0.8 -0.23">
        <joint name="RR_steer" class="module"/>
        <geom name="RR_knuckle" class="module"/>
        <site name="RR_contact" pos="0 0 -0.32" size="0.02"/>
        <body name="RR_wheel">
          <joint name="RR_drive" class="wheel"/>
          <geom name="RR_tyre" class="tyre"/>
          <geom name="RR_tyre_visual" class="tyre_visual"/>
          <site name="RR_load" size="0.35" group="4" rgba="0 0 0 0"/>
        </body>
      </body>
    </body>
  </worldbody>

  <custom>
    <!-- The tyre (sim/tyre.py): stiffnesses per unit wheel load, friction coefficient,
         relaxation lengths and the standstill damping ratio. Parameters: models/README.md. -->
    <numeric name="tyre_cornering_stiffness" data="10"/>  <!-- C_alpha / F_z, 1/rad -->
    <numeric name="tyre_slip_stiffness" data="15"/>  <!-- C_kappa / F_z -->
    <numeric name="tyre_friction" data="0.9"/>  <!-- mu, dry asphalt -->
    <numeric name="tyre_relaxation_lateral" data="0.3"/>  <!-- sigma_alpha, m -->
    <numeric name="tyre_relaxation_longitudinal" data="0.1"/>  <!-- sigma_kappa, m -->
    <numeric name="tyre_damping_ratio" data="0.3"/>  <!-- zeta at standstill -->
  </custom>

  <contact>
    <!-- Wheels are grandchildren of the chassis: MuJoCo only filters parent-child contacts. -->
    <exclude name="FL_chassis" body1="chassis" body2="FL_wheel"/>
    <exclude name="FR_chassis" body1="chassis" body2="FR_wheel"/>
    <exclude name="RL_chassis" body1="chassis" body2="RL_wheel"/>
    <exclude name="RR_chassis" body1="chassis" body2="RR_wheel"/>
  </contact>

  <actuator>
    <position name="FL_steer" joint="FL_steer" class="module"/>
    <position name="FR_steer" joint="FR_steer" class="module"/>
    <position name="RL_steer" joint="RL_steer" class="module"/>
    <position name="RR_steer" joint="RR_steer" class="module"/>
    <velocity name="FL_drive" joint="FL_drive" class="wheel"/>
    <velocity name="FR_drive" joint="FR_drive" class="wheel"/>
    <velocity name="RL_drive" joint="RL_drive" class="wheel"/>
    <velocity name="RR_drive" joint="RR_drive" class="wheel"/>
  </actuator>

  <sensor>
    <gyro name="imu_gyro" site="imu"/>
    <accelerometer name="imu_accel" site="imu"/>
    <velocimeter name="imu_vel" site="imu"/>
    <!-- Velocity of each module's ground point in the module (steering) frame: its direction
         is the tyre slip angle alpha, so eps = delta + alpha comes from the physics. -->
    <velocimeter name="FL_contact_vel" site="FL_contact"/>
    <velocimeter name="FR_contact_vel" site="FR_contact"/>
    <velocimeter name="RL_contact_vel" site="RL_contact"/>
    <velocimeter name="RR_contact_vel" site="RR_contact"/>
    <!-- Wheel loads F_z (normal contact force within each wheel's load site) for the tyre. -->
    <touch name="FL_load" site="FL_load"/>
    <touch name="FR_load" site="FR_load"/>
    <touch name="RL_load" site="RL_load"/>
    <touch name="RR_load" site="RR_load"/>
  </sensor>
</mujoco>
