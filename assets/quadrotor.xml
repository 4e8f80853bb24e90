<!--
  uavnav_mj quadrotor: a 1.2 kg X-configuration quadrotor written for this benchmark.

  Frame: body x forward, y left, z up. Rotors sit on the diagonals at 0.16 m from the centre
  (arm 0.226 m tip to tip). Each rotor is a `general` actuator on a site: thrust along the site's
  +z in [0, 5.886] N (thrust-to-weight 2.0) and a reaction torque about z of +/-0.016 N m per N
  (the gear's 6th entry), spin directions alternating so that the yaw torques cancel in hover.
  Inertia from a 0.6 kg central box plus four 0.15 kg motor+rotor point masses at the arm tips.

  Every geom lives on the single `quadrotor` body that also carries the LiDAR sites, because a
  MuJoCo rangefinder skips only its own site's body. The collision sphere (radius 0.35 m = r_uav)
  encloses the rotor disks at any attitude; the visual geoms have contype = conaffinity = 0.
  Altitude is held by the controller through thrust: there is no joint other than the free joint.
-->
<mujoco model="quadrotor">
  <default>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="1" density="0"/>
    </default>
  </default>
  <worldbody>
    <body name="quadrotor" pos="0 0 0">
      <freejoint name="root"/>
      <!-- box 0.6 kg (0.2 x 0.1 x 0.06 m) + 4 x 0.15 kg at 0.16 m: Ixx 0.00834, Iyy 0.00912, Izz 0.01714 kg m^2 -->
      <inertial pos="0 0 0" mass="1.2" diaginertia="0.00834 0.00912 0.01714"/>
      <geom name="collision" type="sphere" size="0.35" rgba="0.2 0.4 1.0 0.08" contype="1" conaffinity="0" group="3" density="0"/>
      <geom class="visual" name="hull" type="box" size="0.08 0.05 0.03" rgba="0.15 0.25 0.8 1"/>
      <geom class="visual" name="arm_a" type="capsule" fromto="-0.113 -0.113 0 0.113 0.113 0" size="0.012" rgba="0.2 0.2 0.2 1"/>
      <geom class="visual" name="arm_b" type="capsule" fromto="-0.113 0.113 0 0.113 -0.113 0" size="0.012" rgba="0.2 0.2 0.2 1"/>
      <geom class="visual" name="rotor_fl" type="cylinder" pos="0.113 0.113 0.02" size="0.1 0.004" rgba="0.9 0.3 0.2 0.6"/>
      <geom class="visual" name="rotor_bl" type="cylinder" pos="-0.113 0.113 0.02" size="0.1 0.004" rgba="0.3 0.3 0.3 0.6"/>
      <geom class="visual" name="rotor_br" type="cylinder" pos="-0.113 -0.113 0.02" size="0.1 0.004" rgba="0.3 0.3 0.3 0.6"/>
      <geom class="visual" name="rotor_fr" type="cylinder" pos="0.113 -0.113 0.02" size="0.1 0.004" rgba="0.9 0.3 0.2 0.6"/>
      <site name="imu" pos="0 0 0" size="0.01"/>
      <site name="thrust_fl" pos="0.113 0.113 0.02" size="0.01"/>
      <site name="thrust_bl" pos="-0.113 0.113 0.02" size="0.01"/>
      <site name="thrust_br" pos="-0.113 -0.113 0.02" size="0.01"/>
      <site name="thrust_fr" pos="0.113 -0.113 0.02" size="0.01"/>
    </body>
  </worldbody>
  <actuator>
    <!-- spin: fl and br counter-clockwise (reaction torque -z), bl and fr clockwise (+z) -->
    <general name="rotor_fl" site="thrust_fl" gear="0 0 1 0 0 -0.016" ctrllimited="true" ctrlrange="0 5.886"/>
    <general name="rotor_bl" site="thrust_bl" gear="0 0 1 0 0 0.016" ctrllimited="true" ctrlrange="0 5.886"/>
    <general name="rotor_br" site="thrust_br" gear="0 0 1 0 0 -0.016" ctrllimited="true" ctrlrange="0 5.886"/>
    <general name="rotor_fr" site="thrust_fr" gear="0 0 1 0 0 0.016" ctrllimited="true" ctrlrange="0 5.886"/>
  </actuator>
</mujoco>
