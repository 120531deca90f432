<mujoco model="r1pro">
  <!-- Authored by models/r1pro/author.py from facts.toml and sim.toml; do not edit by hand. -->
  <compiler angle="radian" autolimits="true" />
  <option timestep="0.002" integrator="implicitfast" />
  <default>
    <default class="steer">
      <joint damping="0.5" armature="0.01" />
    </default>
    <default class="wheel">
      <joint damping="0.05" armature="0.01" />
    </default>
    <default class="torso">
      <joint damping="2.0" armature="0.1" />
    </default>
    <default class="arm">
      <joint damping="0.5" armature="0.02" />
    </default>
    <default class="gripper">
      <joint damping="1.0" armature="0.001" />
    </default>
    <default class="wheel_geom">
      <geom contype="1" conaffinity="1" condim="3" friction="1.0 0.005 0.0001" rgba="0.2 0.2 0.2 1" />
    </default>
    <default class="link_geom">
      <geom contype="2" conaffinity="0" rgba="0.82 0.82 1 1" />
    </default>
  </default>
  <worldbody>
    <light name="sun" pos="0 0 4" dir="0 0 -1" directional="true" castshadow="false" />
    <geom name="floor" type="plane" size="0 0 0.05" contype="1" conaffinity="3" friction="1.0 0.005 0.0001" rgba="0.6 0.6 0.6 1" />
    <body name="base_link" pos="0.0 0.0 0.0">
      <inertial pos="-0.049262 -8.8054e-05 0.18255" mass="47.63" fullinertia="1.5812 1.4648 2.835 -1.0625e-05 0.053601 5.7054e-06" />
      <freejoint name="floating_base" />
      <geom name="base_link_collision" type="box" pos="-0.06435 -0.0024 0.2127" size="0.16205 0.1765 0.1125" class="link_geom" />
      <body name="steer_motor_link1" pos="0.16897 0.28 0.16415">
        <inertial pos="5.31952128381835e-05 -0.00624267209457385 -0.0555396404916644" mass="1.5" fullinertia="0.000212162349149489 0.000316954731393744 0.000162145991172289 -2.97520144470236e-07 -4.42683116038741e-08 1.69403784664349e-06" />
        <joint name="steer_motor_joint1" axis="0.0 0.0 1.0" class="steer" type="hinge" range="-3.1416 3.1416" />
        <geom name="steer_motor_link1_collision" type="box" pos="0.0 0.0 -0.05555" size="0.0475 0.04 0.07955" class="link_geom" />
        <body name="wheel_motor_link1" pos="0.0 0.0 -0.09415">
          <inertial pos="-4.31647634302479e-10 -0.00307552350808771 -4.57241716017576e-09" mass="1.5" fullinertia="0.000710603853748414 0.00127839921881604 0.000710603853749644 7.85189820792754e-11 1.11318268524093e-16 8.41061935635787e-10" />
          <joint name="wheel_motor_joint1" axis="0.0 1.0 0.0" class="wheel" type="hinge" />
          <geom name="wheel_motor_link1_collision" type="cylinder" pos="0 0 0" size="0.07 0.0277" quat="0.7071067811865476 0.7071067811865475 0.0 0.0" class="wheel_geom" />
        </body>
      </body>
      <body name="steer_motor_link2" pos="0.16897 -0.28 0.16415">
        <inertial pos="5.31952128382251e-05 -0.00624267209457396 -0.0555396404916645" mass="1.5" fullinertia="0.00021216234914949 0.000316954731393744 0.000162145991172289 -2.97520144470226e-07 -4.42683116038049e-08 1.69403784664346e-06" />
        <joint name="steer_motor_joint2" axis="0.0 0.0 1.0" class="steer" type="hinge" range="-3.1416 3.1416" />
        <geom name="steer_motor_link2_collision" type="box" pos="0.0 0.0 -0.05555" size="0.0475 0.04 0.07955" class="link_geom" />
        <body name="wheel_motor_link2" pos="0.0 0.0 -0.09415">
          <inertial pos="-1.4675094472949e-11 0.0 -3.29134289267508e-11" mass="1.5" fullinertia="0.000454213979130143 0.000833150371731175 0.000454213979130967 5.24020921496857e-11 7.75819367993004e-17 5.61309532097866e-10" />
          <joint name="wheel_motor_joint2" axis="0.0 1.0 0.0" class="wheel" type="hinge" />
          <geom name="wheel_motor_link2_collision" type="cylinder" pos="0 0 0" size="0.07 0.0277" quat="0.7071067811865476 0.7071067811865475 0.0 0.0" class="wheel_geom" />
        </body>
      </body>
      <body name="steer_motor_link3" pos="-0.32703 0.0 0.16415">
        <inertial pos="-5.31952127936219e-05 0.00624283665297075 -0.0555396219949674" mass="1.5" fullinertia="0.000212162349149397 0.000316954741430712 0.000162145981135063 -2.97520275092032e-07 4.42674300884034e-08 -1.69357916386513e-06" />
        <joint name="steer_motor_joint3" axis="0.0 0.0 1.0" class="steer" type="hinge" range="-3.1416 3.1416" />
        <geom name="steer_motor_link3_collision" type="box" pos="-5e-05 0.0 -0.05555" size="0.04745 0.04 0.07955" class="link_geom" />
        <body name="wheel_motor_link3" pos="0.0 0.0 -0.09415">
          <inertial pos="1.46749834506466e-11 8.53576078248493e-17 -3.29135607657349e-11" mass="1.5" fullinertia="0.000454213979130143 0.000833150371731176 0.000454213979130968 5.24040985541527e-11 7.72042152127217e-17 5.6144107745668e-10" />
          <joint name="wheel_motor_joint3" axis="0.0 1.0 0.0" class="wheel" type="hinge" />
          <geom name="wheel_motor_link3_collision" type="cylinder" pos="0 0 0" size="0.07 0.0277" quat="0.7071067811865476 0.7071067811865475 0.0 0.0" class="wheel_geom" />
        </body>
      </body>
      <body name="camera_chassis_front_left_link" pos="0.211 0.1327 0.25265" quat="0.4999981633974483 -0.49999999999662686 0.5000018366025516 -0.49999999999662686">
        <inertial pos="0.000323277835475755 4.78149991822718e-10 -0.0219882579639348" mass="0.05" fullinertia="4.54462832821697e-06 4.61003273012912e-06 3.41171862304012e-06 2.03952399181456e-08 1.67430008009798e-07 2.48039176489353e-13" />
      </body>
      <body name="camera_chassis_front_right_link" pos="0.211 -0.1327 0.25265" quat="0.4999981633974483 -0.49999999999662686 0.5000018366025516 -0.49999999999662686">
        <inertial pos="0.000323277835475755 4.78150019578294e-10 -0.0219882579639348" mass="0.05" fullinertia="4.54462832821697e-06 4.61003273012912e-06 3.41171862304012e-06 2.03952399181457e-08 1.67430008009797e-07 2.48039176906879e-13" />
      </body>
      <body name="camera_chassis_left_link" pos="-0.017532 0.32353 0.25265" quat="0.7071054825112363 -0.7071080798594735 0.0 0.0">
        <inertial pos="0.000323277835185057 1.11022302462516e-16 -0.0219882579639346" mass="0.025" fullinertia="4.54462838864579e-06 4.61003266969992e-06 3.41171862304048e-06 2.03953368113986e-08 1.67430008011223e-07 3.62251115376211e-20" />
      </body>
      <body name="camera_chassis_right_link" pos="-0.017532 -0.32353 0.25265" quat="-2.5973434669646147e-06 2.597353007557415e-06 -0.7071080798547033 0.707105482506466">
        <inertial pos="0.000323277835185057 5.55111512312578e-17 -0.0219882579639346" mass="0.025" fullinertia="4.5446283886458e-06 4.61003266969992e-06 3.41171862304049e-06 2.03953368114121e-08 1.67430008011224e-07 2.48543378706463e-21" />
      </body>
      <body name="camera_chassis_rear_link" pos="-0.36106 0.0 0.26465" quat="0.4999981633974483 -0.49999999999662686 -0.5000018366025516 0.49999999999662686">
        <inertial pos="0.000323277835184702 -4.78919875979145e-10 -0.0219882579639346" mass="0.05" fullinertia="4.54462844907529e-06 4.61003260927045e-06 3.41171862304049e-06 2.03954337044852e-08 1.67430008011039e-07 -2.48039158058937e-13" />
      </body>
      <body name="lidar_chassis_left_link" pos="0.15711 0.26215 0.29465">
        <inertial pos="3.92075440169837e-09 -2.05762740179694e-09 0.00386837940826326" mass="0.265" fullinertia="5.9772001346984e-06 5.97583972637199e-06 8.48663964320159e-06 9.00342621801529e-11 -2.25057605271765e-14 -3.78330752163267e-12" />
      </body>
      <body name="imu_chassis_link" pos="0.0018377 0.0 0.25135">
        <inertial pos="-1.8922e-09 3.7565e-09 -0.0015967" mass="0.00069659" fullinertia="1.1719e-08 1.5994e-08 2.6571e-08 -5.088e-15 3.1796e-15 -1.8097e-14" />
      </body>
      <body name="torso_link1" pos="-0.079032 0.0 0.34865">
        <inertial pos="0.00065636 0.0032244 0.23142" mass="5.72" fullinertia="0.10931 0.10736 0.0081222 7.7894e-06 -0.00017473 0.00013778" />
        <joint name="torso_joint1" axis="0.0 1.0 0.0" class="torso" type="hinge" range="-1.1345 1.8326" />
        <geom name="torso_link1_collision" type="box" pos="0.0 0.0 0.19995" size="0.0625 0.0885 0.26245" class="link_geom" />
        <body name="torso_link2" pos="0.0 0.0 0.4">
          <inertial pos="0.0052517 0.014411 0.15711" mass="3.5" fullinertia="0.026081 0.027574 0.0018515 -3.3436e-07 0.00024541 4.2283e-07" />
          <joint name="torso_joint2" axis="0.0 1.0 0.0" class="torso" type="hinge" range="-2.7925 2.5307" />
          <geom name="torso_link2_collision" type="box" pos="0.0 0.0 0.15" size="0.0625 0.0915 0.2125" class="link_geom" />
          <body name="torso_link3" pos="0.0 0.0001005 0.3">
            <inertial pos="-9.8337e-07 -0.0055146 0.020182" mass="3.4" fullinertia="0.0016099 0.0023011 0.0017027 3.5899e-07 2.5497e-07 1.367e-05" />
            <joint name="torso_joint3" axis="0.0 -1.0 0.0" class="torso" type="hinge" range="-1.8326 1.5708" />
            <geom name="torso_link3_collision" type="box" pos="0.0 -0.004 0.0311" size="0.0628 0.0669 0.0936" class="link_geom" />
            <body name="torso_link4" pos="0.0 -0.00010015 0.09962">
              <inertial pos="0.0049601 -1.2497e-05 0.21237" mass="5.0" fullinertia="0.026836 0.013023 0.021541 1.3048e-05 -0.00014074 4.6641e-07" />
              <joint name="torso_joint4" axis="0.0 0.0 1.0" class="torso" type="hinge" range="-3.0543 3.0543" />
              <geom name="torso_link4_collision" type="box" pos="0.0116 0.0 0.19185" size="0.1072 0.1742 0.22275" class="link_geom" />
              <body name="imu_torso_link" pos="0.038399 -0.00074199 0.23026">
                <inertial pos="0.0015967 1.8922e-09 1.3911e-09" mass="0.00069659" fullinertia="2.6571e-08 1.1719e-08 1.5994e-08 3.1796e-15 2.4286e-15 5.6795e-15" />
              </body>
              <body name="head_link" pos="-0.0015468 0.0 0.42653" quat="0.9961948255646447 0.0 0.08715428571348197 0.0">
                <inertial pos="-0.012763 1.3354e-06 0.056558" mass="3.3054" fullinertia="0.012187 0.010358 0.014614 4.2003e-08 0.0001377 9.4374e-08" />
                <body name="camera_head_left_link" pos="0.055442 0.06 0.060701" quat="0.4545265653767166 -0.5416675777303767 0.5416695673901417 -0.4545282349490825">
                  <inertial pos="0.00032328 -4.8468e-10 -0.021988" mass="0.05" fullinertia="4.5446e-06 4.61e-06 3.4117e-06 2.0395e-08 1.6743e-07 -2.5102e-13" />
                </body>
                <body name="camera_head_right_link" pos="0.055442 -0.06 0.060701" quat="0.4545265653767166 -0.5416675777303767 0.5416695673901417 -0.4545282349490825">
                  <inertial pos="0.00032328 -4.8468e-10 -0.021988" mass="0.05" fullinertia="4.5446e-06 4.61e-06 3.4117e-06 2.0395e-08 1.6743e-07 -2.5102e-13" />
                </body>
              </body>
              <body name="left_arm_base_link" pos="-0.00048618 0.097234 0.30302">
                <inertial pos="0.00026981 0.034587 1.3734e-08" mass="1.48" fullinertia="0.0010298 0.0014076 0.0010201 5.2194e-06 -1.2182e-07 -3.9334e-09" />
                <geom name="left_arm_base_link_collision" type="box" pos="0.00215 0.03675 0.0" size="0.06185 0.03675 0.064" class="link_geom" />
                <body name="left_arm_link1" pos="0.0 0.0735 0.0">
                  <inertial pos="0.00042258 0.074131 7.9156e-05" mass="1.135" fullinertia="0.00061603 0.00030259 0.00047136 -1.1635e-06 -6.9725e-07 -6.2894e-07" />
                  <joint name="left_arm_joint1" axis="0.0 1.0 0.0" class="arm" type="hinge" range="-4.4506 1.309" />
                  <geom name="left_arm_link1_collision" type="box" pos="0.0005 0.06585 5e-05" size="0.0245 0.06585 0.05035" class="link_geom" />
                  <body name="left_arm_link2" pos="0.025012 0.081265 0.0">
                    <inertial pos="-0.026826 -0.0040392 -0.031835" mass="0.92" fullinertia="0.00037378 0.00033872 0.00032361 -7.5909e-07 2.9042e-06 1.2166e-05" />
                    <joint name="left_arm_joint2" axis="1.0 0.0 0.0" class="arm" type="hinge" range="-0.1745 3.1416" />
                    <geom name="left_arm_link2_collision" type="box" pos="-0.025 0.0004 -0.01925" size="0.0543 0.0574 0.07405" class="link_geom" />
                    <body name="left_arm_link3" pos="-0.025012 0.0 -0.1155">
                      <inertial pos="0.0053849 -0.00086892 -0.1126" mass="1.245" fullinertia="0.00072339 0.00073856 0.00037352 -3.3477e-06 -0.00012824 -8.3574e-06" />
                      <joint name="left_arm_joint3" axis="0.0 0.0 1.0" class="arm" type="hinge" range="-2.356196 2.356196" />
                      <geom name="left_arm_link3_collision" type="box" pos="0.0003 0.0 -0.10515" size="0.0477 0.0462 0.12695" class="link_geom" />
                      <body name="left_arm_link4" pos="0.0 0.035065 -0.1945">
                        <inertial pos="-0.0011018 -0.036243 -0.042164" mass="0.827" fullinertia="0.00013884 0.00019751 0.00010229 7.8394e-08 3.5926e-06 1.4227e-06" />
                        <joint name="left_arm_joint4" axis="0.0 1.0 0.0" class="arm" type="hinge" range="-2.0944 0.3491" />
                        <geom name="left_arm_link4_collision" type="box" pos="0.0007 -0.03505 -0.03925" size="0.0427 0.04485 0.07525" class="link_geom" />
                        <body name="left_arm_link5" pos="0.0 -0.035065 -0.095">
                          <inertial pos="3.7881e-07 -0.0028035 -0.062981" mass="0.939" fullinertia="0.00070496 0.00067006 0.00032998 1.4329e-08 -2.9036e-09 -5.1951e-05" />
                          <joint name="left_arm_joint5" axis="0.0 0.0 1.0" class="arm" type="hinge" range="-2.356196 2.356196" />
                          <geom name="left_arm_link5_collision" type="box" pos="0.0 -0.0005 -0.0783" size="0.0408 0.0413 0.1083" class="link_geom" />
                          <body name="left_arm_link6" pos="0.0 -0.028 -0.16305">
                            <inertial pos="0.0017919 0.027487 0.00025471" mass="0.527" fullinertia="8.5442e-05 8.1186e-05 8.2736e-05 -1.5351e-07 8.3797e-07 -2.1972e-08" />
                            <joint name="left_arm_joint6" axis="0.0 1.0 0.0" class="arm" type="hinge" range="-1.047198 1.047198" />
                            <geom name="left_arm_link6_collision" type="box" pos="0.00025 0.02425 0.0" size="0.02925 0.03175 0.0295" class="link_geom" />
                            <body name="left_arm_link7" pos="0.0295 0.028 0.0">
                              <inertial pos="-0.022945 8.4007e-07 -0.056525" mass="0.185" fullinertia="4.2564e-05 4.5515e-05 4.7946e-05 -2.1577e-09 -6.9368e-06 -1.9389e-09" />
                              <joint name="left_arm_joint7" axis="1.0 0.0 0.0" class="arm" type="hinge" range="-1.5708 1.5708" />
                              <geom name="left_arm_link7_collision" type="box" pos="-0.024 0.0 -0.0342" size="0.0345 0.03 0.0573" class="link_geom" />
                              <body name="left_gripper_link" pos="-0.0295 0.0 -0.16065">
                                <inertial pos="-2.2589e-07 -5.2175e-08 0.031107" mass="0.24625" fullinertia="0.00016511 9.8651e-05 0.00017588 9.5318e-07 5.0942e-10 -1.8604e-10" />
                                <geom name="left_gripper_link_collision" type="box" pos="0.0 0.0 0.03835" size="0.03 0.0542 0.03835" class="link_geom" />
                                <body name="left_D405_link" pos="0.074703 0.009582 0.019134" quat="0.24277264993647352 0.6670528947169286 -0.6618725001448433 -0.24088725504808853">
                                  <inertial pos="0.0090471 0.015519 -0.008196" mass="0.175" fullinertia="2.7808e-05 2.1895e-05 2.0771e-05 -4.088e-10 1.5055e-08 -3.7327e-06" />
                                </body>
                                <body name="left_gripper_finger_link1" pos="-8.8709e-05 0.013453 -0.03689">
                                  <inertial pos="0.0056571 -0.015027 0.01959" mass="0.020196" fullinertia="6.4827e-06 5.7129e-06 2.4057e-06 7.3969e-08 -4.4977e-08 -3.9973e-07" />
                                  <joint name="left_gripper_finger_joint1" axis="0.0 1.0 0.0" class="gripper" type="slide" range="0.0 0.05" />
                                  <geom name="left_gripper_finger_link1_collision" type="box" pos="0.0047 -0.03005 0.0045" size="0.0188 0.03485 0.046" class="link_geom" />
                                </body>
                                <body name="left_gripper_finger_link2" pos="8.9046e-05 -0.013453 -0.03689">
                                  <inertial pos="-0.0056573 0.015027 0.01959" mass="0.020196" fullinertia="6.4827e-06 5.7129e-06 2.4057e-06 7.3965e-08 4.5014e-08 3.9974e-07" />
                                  <joint name="left_gripper_finger_joint2" axis="0.0 1.0 0.0" class="gripper" type="slide" range="-0.05 0.0" />
                                  <geom name="left_gripper_finger_link2_collision" type="box" pos="-0.0047 0.03005 0.0045" size="0.0188 0.03485 0.046" class="link_geom" />
                                </body>
                              </body>
                            </body>
                          </body>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
              <body name="right_arm_base_link" pos="-0.00048706 -0.097236 0.30302">
                <inertial pos="-0.00026981 -0.034587 -3.669e-08" mass="1.48" fullinertia="0.0010298 0.0014076 0.0010201 5.2194e-06 1.2188e-07 5.1015e-09" />
                <geom name="right_arm_base_link_collision" type="box" pos="-0.00215 -0.03675 0.0" size="0.06185 0.03675 0.064" class="link_geom" />
                <body name="right_arm_link1" pos="0.0 -0.0735 0.0">
                  <inertial pos="-0.00042261 -0.074132 7.8365e-05" mass="1.135" fullinertia="0.00061603 0.00030259 0.00047135 -1.1635e-06 6.9785e-07 6.2359e-07" />
                  <joint name="right_arm_joint1" axis="0.0 1.0 0.0" class="arm" type="hinge" range="-4.4506 1.309" />
                  <geom name="right_arm_link1_collision" type="box" pos="-0.0005 -0.06585 5e-05" size="0.0245 0.06585 0.05035" class="link_geom" />
                  <body name="right_arm_link2" pos="0.023988 -0.081265 0.0">
                    <inertial pos="-0.022361 0.0049527 -0.032732" mass="0.92" fullinertia="0.00038179 0.00034188 0.00032895 2.6532e-07 -3.6367e-06 -8.4407e-06" />
                    <joint name="right_arm_joint2" axis="1.0 0.0 0.0" class="arm" type="hinge" range="-3.1416 0.1745" />
                    <geom name="right_arm_link2_collision" type="box" pos="-0.024 -0.0004 -0.01935" size="0.0543 0.0574 0.07415" class="link_geom" />
                    <body name="right_arm_link3" pos="-0.023988 0.0 -0.1155">
                      <inertial pos="0.0053839 -0.00087109 -0.11261" mass="1.245" fullinertia="0.00072336 0.00073854 0.00037348 -3.3628e-06 -0.00012821 -8.3749e-06" />
                      <joint name="right_arm_joint3" axis="0.0 0.0 1.0" class="arm" type="hinge" range="-2.356196 2.356196" />
                      <geom name="right_arm_link3_collision" type="box" pos="0.0003 0.0 -0.10515" size="0.0477 0.0462 0.12695" class="link_geom" />
                      <body name="right_arm_link4" pos="0.0 0.035058 -0.1945">
                        <inertial pos="-0.00058877 -0.035687 -0.057422" mass="0.827" fullinertia="0.00016157 0.00022024 0.00012683 7.8184e-08 3.5925e-06 1.4211e-06" />
                        <joint name="right_arm_joint4" axis="0.0 1.0 0.0" class="arm" type="hinge" range="-2.0944 0.3491" />
                        <geom name="right_arm_link4_collision" type="box" pos="0.0007 -0.03505 -0.03925" size="0.0427 0.04485 0.07525" class="link_geom" />
                        <body name="right_arm_link5" pos="0.0 -0.035058 -0.095">
                          <inertial pos="-2.2815e-07 0.0031762 -0.07334" mass="0.63" fullinertia="0.00069134 0.00065644 0.00031157 1.4191e-08 3.837e-09 5.1952e-05" />
                          <joint name="right_arm_joint5" axis="0.0 0.0 1.0" class="arm" type="hinge" range="-2.356196 2.356196" />
                          <geom name="right_arm_link5_collision" type="box" pos="0.0 0.0005 -0.09325" size="0.0408 0.0413 0.09325" class="link_geom" />
                          <body name="right_arm_link6" pos="0.0 0.028001 -0.16305">
                            <inertial pos="0.0017914 -0.027486 0.00025485" mass="0.527" fullinertia="8.5442e-05 8.1185e-05 8.2736e-05 1.5357e-07 8.3693e-07 2.2221e-08" />
                            <joint name="right_arm_joint6" axis="0.0 1.0 0.0" class="arm" type="hinge" range="-1.047198 1.047198" />
                            <geom name="right_arm_link6_collision" type="box" pos="0.00025 -0.02425 0.0" size="0.02925 0.03175 0.0295" class="link_geom" />
                            <body name="right_arm_link7" pos="0.0295 -0.028001 0.0">
                              <inertial pos="-0.022945 2.2938e-07 -0.056523" mass="0.185" fullinertia="7.8535e-05 9.467e-05 6.1128e-05 -9.5509e-10 -2.8712e-05 9.104e-11" />
                              <joint name="right_arm_joint7" axis="1.0 0.0 0.0" class="arm" type="hinge" range="-1.5708 1.5708" />
                              <geom name="right_arm_link7_collision" type="box" pos="-0.024 5e-05 -0.0342" size="0.0345 0.02995 0.0573" class="link_geom" />
                              <body name="right_gripper_link" pos="-0.0295 0.0 -0.16065">
                                <inertial pos="-2.2589e-07 -5.2175e-08 0.031107" mass="0.24625" fullinertia="0.00016511 9.8651e-05 0.00017588 9.5318e-07 5.0942e-10 -1.8604e-10" />
                                <geom name="right_gripper_link_collision" type="box" pos="0.0 0.0 0.03835" size="0.03 0.0542 0.03835" class="link_geom" />
                                <body name="right_D405_link" pos="0.074703 0.009582 0.019134" quat="0.24277264993647352 0.6670528947169286 -0.6618725001448433 -0.24088725504808853">
                                  <inertial pos="0.0090471 0.015519 -0.008196" mass="0.175" fullinertia="2.7808e-05 2.1895e-05 2.0771e-05 -4.088e-10 1.5055e-08 -3.7327e-06" />
                                </body>
                                <body name="right_gripper_finger_link1" pos="-8.8709e-05 0.013453 -0.03689">
                                  <inertial pos="0.0056571 -0.015027 0.01959" mass="0.027" fullinertia="6.4827e-06 5.7129e-06 2.4057e-06 7.3969e-08 -4.4977e-08 -3.9973e-07" />
                                  <joint name="right_gripper_finger_joint1" axis="0.0 1.0 0.0" class="gripper" type="slide" range="0.0 0.05" />
                                  <geom name="right_gripper_finger_link1_collision" type="box" pos="0.0047 -0.03005 0.0045" size="0.0188 0.03485 0.046" class="link_geom" />
                                </body>
                                <body name="right_gripper_finger_link2" pos="8.9046e-05 -0.013453 -0.03689">
                                  <inertial pos="-0.0056573 0.015027 0.01959" mass="0.027" fullinertia="6.4827e-06 5.7129e-06 2.4057e-06 7.3965e-08 4.5014e-08 3.9974e-07" />
                                  <joint name="right_gripper_finger_joint2" axis="0.0 1.0 0.0" class="gripper" type="slide" range="-0.05 0.0" />
                                  <geom name="right_gripper_finger_link2_collision" type="box" pos="-0.0047 0.03005 0.0045" size="0.0188 0.03485 0.046" class="link_geom" />
                                </body>
                              </body>
                            </body>
                          </body>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <contact>
    <pair geom1="left_arm_link3_collision" geom2="base_link_collision" />
    <pair geom1="left_arm_link3_collision" geom2="torso_link1_collision" />
    <pair geom1="left_arm_link3_collision" geom2="torso_link2_collision" />
    <pair geom1="left_arm_link3_collision" geom2="torso_link3_collision" />
    <pair geom1="left_arm_link4_collision" geom2="base_link_collision" />
    <pair geom1="left_arm_link4_collision" geom2="torso_link1_collision" />
    <pair geom1="left_arm_link4_collision" geom2="torso_link2_collision" />
    <pair geom1="left_arm_link4_collision" geom2="torso_link3_collision" />
    <pair geom1="left_arm_link5_collision" geom2="base_link_collision" />
    <pair geom1="left_arm_link5_collision" geom2="torso_link1_collision" />
    <pair geom1="left_arm_link5_collision" geom2="torso_link2_collision" />
    <pair geom1="left_arm_link5_collision" geom2="torso_link3_collision" />
    <pair geom1="left_arm_link6_collision" geom2="base_link_collision" />
    <pair geom1="left_arm_link6_collision" geom2="torso_link1_collision" />
    <pair geom1="left_arm_link6_collision" geom2="torso_link2_collision" />
    <pair geom1="left_arm_link6_collision" geom2="torso_link3_collision" />
    <pair geom1="left_arm_link7_collision" geom2="base_link_collision" />
    <pair geom1="left_arm_link7_collision" geom2="torso_link1_collision" />
    <pair geom1="left_arm_link7_collision" geom2="torso_link2_collision" />
    <pair geom1="left_arm_link7_collision" geom2="torso_link3_collision" />
    <pair geom1="left_gripper_link_collision" geom2="base_link_collision" />
    <pair geom1="left_gripper_link_collision" geom2="torso_link1_collision" />
    <pair geom1="left_gripper_link_collision" geom2="torso_link2_collision" />
    <pair geom1="left_gripper_link_collision" geom2="torso_link3_collision" />
    <pair geom1="right_arm_link3_collision" geom2="base_link_collision" />
    <pair geom1="right_arm_link3_collision" geom2="torso_link1_collision" />
    <pair geom1="right_arm_link3_collision" geom2="torso_link2_collision" />
    <pair geom1="right_arm_link3_collision" geom2="torso_link3_collision" />
    <pair geom1="right_arm_link4_collision" geom2="base_link_collision" />
    <pair geom1="right_arm_link4_collision" geom2="torso_link1_collision" />
    <pair geom1="right_arm_link4_collision" geom2="torso_link2_collision" />
    <pair geom1="right_arm_link4_collision" geom2="torso_link3_collision" />
    <pair geom1="right_arm_link5_collision" geom2="base_link_collision" />
    <pair geom1="right_arm_link5_collision" geom2="torso_link1_collision" />
    <pair geom1="right_arm_link5_collision" geom2="torso_link2_collision" />
    <pair geom1="right_arm_link5_collision" geom2="torso_link3_collision" />
    <pair geom1="right_arm_link6_collision" geom2="base_link_collision" />
    <pair geom1="right_arm_link6_collision" geom2="torso_link1_collision" />
    <pair geom1="right_arm_link6_collision" geom2="torso_link2_collision" />
    <pair geom1="right_arm_link6_collision" geom2="torso_link3_collision" />
    <pair geom1="right_arm_link7_collision" geom2="base_link_collision" />
    <pair geom1="right_arm_link7_collision" geom2="torso_link1_collision" />
    <pair geom1="right_arm_link7_collision" geom2="torso_link2_collision" />
    <pair geom1="right_arm_link7_collision" geom2="torso_link3_collision" />
    <pair geom1="right_gripper_link_collision" geom2="base_link_collision" />
    <pair geom1="right_gripper_link_collision" geom2="torso_link1_collision" />
    <pair geom1="right_gripper_link_collision" geom2="torso_link2_collision" />
    <pair geom1="right_gripper_link_collision" geom2="torso_link3_collision" />
    <pair geom1="left_arm_link3_collision" geom2="right_arm_link3_collision" />
    <pair geom1="left_arm_link3_collision" geom2="right_arm_link4_collision" />
    <pair geom1="left_arm_link3_collision" geom2="right_arm_link5_collision" />
    <pair geom1="left_arm_link3_collision" geom2="right_arm_link6_collision" />
    <pair geom1="left_arm_link3_collision" geom2="right_arm_link7_collision" />
    <pair geom1="left_arm_link3_collision" geom2="right_gripper_link_collision" />
    <pair geom1="left_arm_link4_collision" geom2="right_arm_link3_collision" />
    <pair geom1="left_arm_link4_collision" geom2="right_arm_link4_collision" />
    <pair geom1="left_arm_link4_collision" geom2="right_arm_link5_collision" />
    <pair geom1="left_arm_link4_collision" geom2="right_arm_link6_collision" />
    <pair geom1="left_arm_link4_collision" geom2="right_arm_link7_collision" />
    <pair geom1="left_arm_link4_collision" geom2="right_gripper_link_collision" />
    <pair geom1="left_arm_link5_collision" geom2="right_arm_link3_collision" />
    <pair geom1="left_arm_link5_collision" geom2="right_arm_link4_collision" />
    <pair geom1="left_arm_link5_collision" geom2="right_arm_link5_collision" />
    <pair geom1="left_arm_link5_collision" geom2="right_arm_link6_collision" />
    <pair geom1="left_arm_link5_collision" geom2="right_arm_link7_collision" />
    <pair geom1="left_arm_link5_collision" geom2="right_gripper_link_collision" />
    <pair geom1="left_arm_link6_collision" geom2="right_arm_link3_collision" />
    <pair geom1="left_arm_link6_collision" geom2="right_arm_link4_collision" />
    <pair geom1="left_arm_link6_collision" geom2="right_arm_link5_collision" />
    <pair geom1="left_arm_link6_collision" geom2="right_arm_link6_collision" />
    <pair geom1="left_arm_link6_collision" geom2="right_arm_link7_collision" />
    <pair geom1="left_arm_link6_collision" geom2="right_gripper_link_collision" />
    <pair geom1="left_arm_link7_collision" geom2="right_arm_link3_collision" />
    <pair geom1="left_arm_link7_collision" geom2="right_arm_link4_collision" />
    <pair geom1="left_arm_link7_collision" geom2="right_arm_link5_collision" />
    <pair geom1="left_arm_link7_collision" geom2="right_arm_link6_collision" />
    <pair geom1="left_arm_link7_collision" geom2="right_arm_link7_collision" />
    <pair geom1="left_arm_link7_collision" geom2="right_gripper_link_collision" />
    <pair geom1="left_gripper_link_collision" geom2="right_arm_link3_collision" />
    <pair geom1="left_gripper_link_collision" geom2="right_arm_link4_collision" />
    <pair geom1="left_gripper_link_collision" geom2="right_arm_link5_collision" />
    <pair geom1="left_gripper_link_collision" geom2="right_arm_link6_collision" />
    <pair geom1="left_gripper_link_collision" geom2="right_arm_link7_collision" />
    <pair geom1="left_gripper_link_collision" geom2="right_gripper_link_collision" />
    <pair geom1="left_arm_link6_collision" geom2="torso_link4_collision" />
    <pair geom1="left_arm_link7_collision" geom2="torso_link4_collision" />
    <pair geom1="left_gripper_link_collision" geom2="torso_link4_collision" />
    <pair geom1="right_arm_link6_collision" geom2="torso_link4_collision" />
    <pair geom1="right_arm_link7_collision" geom2="torso_link4_collision" />
    <pair geom1="right_gripper_link_collision" geom2="torso_link4_collision" />
  </contact>
  <actuator>
    <position name="steer_motor_joint1" joint="steer_motor_joint1" forcerange="-50.0 50.0" kp="500.0" kv="10.0" ctrlrange="-3.1416 3.1416" />
    <velocity name="wheel_motor_joint1" joint="wheel_motor_joint1" forcerange="-30.0 30.0" kv="10.0" ctrlrange="-30.0 30.0" />
    <position name="steer_motor_joint2" joint="steer_motor_joint2" forcerange="-50.0 50.0" kp="500.0" kv="10.0" ctrlrange="-3.1416 3.1416" />
    <velocity name="wheel_motor_joint2" joint="wheel_motor_joint2" forcerange="-30.0 30.0" kv="10.0" ctrlrange="-30.0 30.0" />
    <position name="steer_motor_joint3" joint="steer_motor_joint3" forcerange="-50.0 50.0" kp="500.0" kv="10.0" ctrlrange="-3.1416 3.1416" />
    <velocity name="wheel_motor_joint3" joint="wheel_motor_joint3" forcerange="-30.0 30.0" kv="10.0" ctrlrange="-30.0 30.0" />
    <position name="torso_joint1" joint="torso_joint1" forcerange="-100.0 100.0" kp="2000.0" kv="100.0" ctrlrange="-1.1345 1.8326" />
    <position name="torso_joint2" joint="torso_joint2" forcerange="-100.0 100.0" kp="2000.0" kv="100.0" ctrlrange="-2.7925 2.5307" />
    <position name="torso_joint3" joint="torso_joint3" forcerange="-100.0 100.0" kp="2000.0" kv="100.0" ctrlrange="-1.8326 1.5708" />
    <position name="torso_joint4" joint="torso_joint4" forcerange="-100.0 100.0" kp="2000.0" kv="100.0" ctrlrange="-3.0543 3.0543" />
    <position name="left_arm_joint1" joint="left_arm_joint1" forcerange="-55.0 55.0" kp="1100.0" kv="27.5" ctrlrange="-4.4506 1.309" />
    <position name="left_arm_joint2" joint="left_arm_joint2" forcerange="-55.0 55.0" kp="1100.0" kv="27.5" ctrlrange="-0.1745 3.1416" />
    <position name="left_arm_joint3" joint="left_arm_joint3" forcerange="-25.0 25.0" kp="500.0" kv="12.5" ctrlrange="-2.356196 2.356196" />
    <position name="left_arm_joint4" joint="left_arm_joint4" forcerange="-25.0 25.0" kp="500.0" kv="12.5" ctrlrange="-2.0944 0.3491" />
    <position name="left_arm_joint5" joint="left_arm_joint5" forcerange="-18.0 18.0" kp="360.0" kv="9.0" ctrlrange="-2.356196 2.356196" />
    <position name="left_arm_joint6" joint="left_arm_joint6" forcerange="-18.0 18.0" kp="360.0" kv="9.0" ctrlrange="-1.047198 1.047198" />
    <position name="left_arm_joint7" joint="left_arm_joint7" forcerange="-18.0 18.0" kp="360.0" kv="9.0" ctrlrange="-1.5708 1.5708" />
    <position name="left_gripper_finger_joint1" joint="left_gripper_finger_joint1" forcerange="-100.0 100.0" kp="200.0" kv="5.0" ctrlrange="0.0 0.05" />
    <position name="left_gripper_finger_joint2" joint="left_gripper_finger_joint2" forcerange="-100.0 100.0" kp="200.0" kv="5.0" ctrlrange="-0.05 0.0" />
    <position name="right_arm_joint1" joint="right_arm_joint1" forcerange="-55.0 55.0" kp="1100.0" kv="27.5" ctrlrange="-4.4506 1.309" />
    <position name="right_arm_joint2" joint="right_arm_joint2" forcerange="-55.0 55.0" kp="1100.0" kv="27.5" ctrlrange="-3.1416 0.1745" />
    <position name="right_arm_joint3" joint="right_arm_joint3" forcerange="-25.0 25.0" kp="500.0" kv="12.5" ctrlrange="-2.356196 2.356196" />
    <position name="right_arm_joint4" joint="right_arm_joint4" forcerange="-25.0 25.0" kp="500.0" kv="12.5" ctrlrange="-2.0944 0.3491" />
    <position name="right_arm_joint5" joint="right_arm_joint5" forcerange="-18.0 18.0" kp="360.0" kv="9.0" ctrlrange="-2.356196 2.356196" />
    <position name="right_arm_joint6" joint="right_arm_joint6" forcerange="-18.0 18.0" kp="360.0" kv="9.0" ctrlrange="-1.047198 1.047198" />
    <position name="right_arm_joint7" joint="right_arm_joint7" forcerange="-18.0 18.0" kp="360.0" kv="9.0" ctrlrange="-1.5708 1.5708" />
    <position name="right_gripper_finger_joint1" joint="right_gripper_finger_joint1" forcerange="-100.0 100.0" kp="200.0" kv="5.0" ctrlrange="0.0 0.05" />
    <position name="right_gripper_finger_joint2" joint="right_gripper_finger_joint2" forcerange="-100.0 100.0" kp="200.0" kv="5.0" ctrlrange="-0.05 0.0" />
  </actuator>
</mujoco>
