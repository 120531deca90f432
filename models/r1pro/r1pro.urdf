<?xml version="1.0" encoding="utf-8"?>
<robot name="r1_pro_with_gripper">
  <!-- Authored by models/r1pro/author.py from facts.toml; do not edit by hand. -->
  <link name="base_link">
    <inertial>
      <origin xyz="-0.049262 -8.8054e-05 0.18255" rpy="0 0 0" />
      <mass value="47.63" />
      <inertia ixx="1.5812" ixy="-1.0625e-05" ixz="0.053601" iyy="1.4648" iyz="5.7054e-06" izz="2.835" />
    </inertial>
    <visual>
      <origin xyz="-0.06435 -0.0024 0.2127" rpy="0 0 0" />
      <geometry>
        <box size="0.3241 0.353 0.225" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="-0.06435 -0.0024 0.2127" rpy="0 0 0" />
      <geometry>
        <box size="0.3241 0.353 0.225" />
      </geometry>
    </collision>
  </link>
  <link name="steer_motor_link1">
    <inertial>
      <origin xyz="5.31952128381835e-05 -0.00624267209457385 -0.0555396404916644" rpy="0 0 0" />
      <mass value="1.5" />
      <inertia ixx="0.000212162349149489" ixy="-2.97520144470236e-07" ixz="-4.42683116038741e-08" iyy="0.000316954731393744" iyz="1.69403784664349e-06" izz="0.000162145991172289" />
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 -0.05555" rpy="0 0 0" />
      <geometry>
        <box size="0.095 0.08 0.1591" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 -0.05555" rpy="0 0 0" />
      <geometry>
        <box size="0.095 0.08 0.1591" />
      </geometry>
    </collision>
  </link>
  <link name="wheel_motor_link1">
    <inertial>
      <origin xyz="-4.31647634302479e-10 -0.00307552350808771 -4.57241716017576e-09" rpy="0 0 0" />
      <mass value="1.5" />
      <inertia ixx="0.000710603853748414" ixy="7.85189820792754e-11" ixz="1.11318268524093e-16" iyy="0.00127839921881604" iyz="8.41061935635787e-10" izz="0.000710603853749644" />
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0" />
      <geometry>
        <cylinder radius="0.07" length="0.0554" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0" />
      <geometry>
        <cylinder radius="0.07" length="0.0554" />
      </geometry>
    </collision>
  </link>
  <link name="steer_motor_link2">
    <inertial>
      <origin xyz="5.31952128382251e-05 -0.00624267209457396 -0.0555396404916645" rpy="0 0 0" />
      <mass value="1.5" />
      <inertia ixx="0.00021216234914949" ixy="-2.97520144470226e-07" ixz="-4.42683116038049e-08" iyy="0.000316954731393744" iyz="1.69403784664346e-06" izz="0.000162145991172289" />
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 -0.05555" rpy="0 0 0" />
      <geometry>
        <box size="0.095 0.08 0.1591" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 -0.05555" rpy="0 0 0" />
      <geometry>
        <box size="0.095 0.08 0.1591" />
      </geometry>
    </collision>
  </link>
  <link name="wheel_motor_link2">
    <inertial>
      <origin xyz="-1.4675094472949e-11 0.0 -3.29134289267508e-11" rpy="0 0 0" />
      <mass value="1.5" />
      <inertia ixx="0.000454213979130143" ixy="5.24020921496857e-11" ixz="7.75819367993004e-17" iyy="0.000833150371731175" iyz="5.61309532097866e-10" izz="0.000454213979130967" />
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0" />
      <geometry>
        <cylinder radius="0.07" length="0.0554" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0" />
      <geometry>
        <cylinder radius="0.07" length="0.0554" />
      </geometry>
    </collision>
  </link>
  <link name="steer_motor_link3">
    <inertial>
      <origin xyz="-5.31952127936219e-05 0.00624283665297075 -0.0555396219949674" rpy="0 0 0" />
      <mass value="1.5" />
      <inertia ixx="0.000212162349149397" ixy="-2.97520275092032e-07" ixz="4.42674300884034e-08" iyy="0.000316954741430712" iyz="-1.69357916386513e-06" izz="0.000162145981135063" />
    </inertial>
    <visual>
      <origin xyz="-5e-05 0.0 -0.05555" rpy="0 0 0" />
      <geometry>
        <box size="0.0949 0.08 0.1591" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="-5e-05 0.0 -0.05555" rpy="0 0 0" />
      <geometry>
        <box size="0.0949 0.08 0.1591" />
      </geometry>
    </collision>
  </link>
  <link name="wheel_motor_link3">
    <inertial>
      <origin xyz="1.46749834506466e-11 8.53576078248493e-17 -3.29135607657349e-11" rpy="0 0 0" />
      <mass value="1.5" />
      <inertia ixx="0.000454213979130143" ixy="5.24040985541527e-11" ixz="7.72042152127217e-17" iyy="0.000833150371731176" iyz="5.6144107745668e-10" izz="0.000454213979130968" />
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0" />
      <geometry>
        <cylinder radius="0.07" length="0.0554" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0" />
      <geometry>
        <cylinder radius="0.07" length="0.0554" />
      </geometry>
    </collision>
  </link>
  <link name="camera_chassis_front_left_link">
    <inertial>
      <origin xyz="0.000323277835475755 4.78149991822718e-10 -0.0219882579639348" rpy="0 0 0" />
      <mass value="0.05" />
      <inertia ixx="4.54462832821697e-06" ixy="2.03952399181456e-08" ixz="1.67430008009798e-07" iyy="4.61003273012912e-06" iyz="2.48039176489353e-13" izz="3.41171862304012e-06" />
    </inertial>
  </link>
  <link name="camera_chassis_front_right_link">
    <inertial>
      <origin xyz="0.000323277835475755 4.78150019578294e-10 -0.0219882579639348" rpy="0 0 0" />
      <mass value="0.05" />
      <inertia ixx="4.54462832821697e-06" ixy="2.03952399181457e-08" ixz="1.67430008009797e-07" iyy="4.61003273012912e-06" iyz="2.48039176906879e-13" izz="3.41171862304012e-06" />
    </inertial>
  </link>
  <link name="camera_chassis_left_link">
    <inertial>
      <origin xyz="0.000323277835185057 1.11022302462516e-16 -0.0219882579639346" rpy="0 0 0" />
      <mass value="0.025" />
      <inertia ixx="4.54462838864579e-06" ixy="2.03953368113986e-08" ixz="1.67430008011223e-07" iyy="4.61003266969992e-06" iyz="3.62251115376211e-20" izz="3.41171862304048e-06" />
    </inertial>
  </link>
  <link name="camera_chassis_right_link">
    <inertial>
      <origin xyz="0.000323277835185057 5.55111512312578e-17 -0.0219882579639346" rpy="0 0 0" />
      <mass value="0.025" />
      <inertia ixx="4.5446283886458e-06" ixy="2.03953368114121e-08" ixz="1.67430008011224e-07" iyy="4.61003266969992e-06" iyz="2.48543378706463e-21" izz="3.41171862304049e-06" />
    </inertial>
  </link>
  <link name="camera_chassis_rear_link">
    <inertial>
      <origin xyz="0.000323277835184702 -4.78919875979145e-10 -0.0219882579639346" rpy="0 0 0" />
      <mass value="0.05" />
      <inertia ixx="4.54462844907529e-06" ixy="2.03954337044852e-08" ixz="1.67430008011039e-07" iyy="4.61003260927045e-06" iyz="-2.48039158058937e-13" izz="3.41171862304049e-06" />
    </inertial>
  </link>
  <link name="lidar_chassis_left_link">
    <inertial>
      <origin xyz="3.92075440169837e-09 -2.05762740179694e-09 0.00386837940826326" rpy="0 0 0" />
      <mass value="0.265" />
      <inertia ixx="5.9772001346984e-06" ixy="9.00342621801529e-11" ixz="-2.25057605271765e-14" iyy="5.97583972637199e-06" iyz="-3.78330752163267e-12" izz="8.48663964320159e-06" />
    </inertial>
  </link>
  <link name="imu_chassis_link">
    <inertial>
      <origin xyz="-1.8922e-09 3.7565e-09 -0.0015967" rpy="0 0 0" />
      <mass value="0.00069659" />
      <inertia ixx="1.1719e-08" ixy="-5.088e-15" ixz="3.1796e-15" iyy="1.5994e-08" iyz="-1.8097e-14" izz="2.6571e-08" />
    </inertial>
  </link>
  <link name="torso_link1">
    <inertial>
      <origin xyz="0.00065636 0.0032244 0.23142" rpy="0 0 0" />
      <mass value="5.72" />
      <inertia ixx="0.10931" ixy="7.7894e-06" ixz="-0.00017473" iyy="0.10736" iyz="0.00013778" izz="0.0081222" />
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.19995" rpy="0 0 0" />
      <geometry>
        <box size="0.125 0.177 0.5249" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.19995" rpy="0 0 0" />
      <geometry>
        <box size="0.125 0.177 0.5249" />
      </geometry>
    </collision>
  </link>
  <link name="torso_link2">
    <inertial>
      <origin xyz="0.0052517 0.014411 0.15711" rpy="0 0 0" />
      <mass value="3.5" />
      <inertia ixx="0.026081" ixy="-3.3436e-07" ixz="0.00024541" iyy="0.027574" iyz="4.2283e-07" izz="0.0018515" />
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.15" rpy="0 0 0" />
      <geometry>
        <box size="0.125 0.183 0.425" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.15" rpy="0 0 0" />
      <geometry>
        <box size="0.125 0.183 0.425" />
      </geometry>
    </collision>
  </link>
  <link name="torso_link3">
    <inertial>
      <origin xyz="-9.8337e-07 -0.0055146 0.020182" rpy="0 0 0" />
      <mass value="3.4" />
      <inertia ixx="0.0016099" ixy="3.5899e-07" ixz="2.5497e-07" iyy="0.0023011" iyz="1.367e-05" izz="0.0017027" />
    </inertial>
    <visual>
      <origin xyz="0.0 -0.004 0.0311" rpy="0 0 0" />
      <geometry>
        <box size="0.1256 0.1338 0.1872" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0.0 -0.004 0.0311" rpy="0 0 0" />
      <geometry>
        <box size="0.1256 0.1338 0.1872" />
      </geometry>
    </collision>
  </link>
  <link name="torso_link4">
    <inertial>
      <origin xyz="0.0049601 -1.2497e-05 0.21237" rpy="0 0 0" />
      <mass value="5.0" />
      <inertia ixx="0.026836" ixy="1.3048e-05" ixz="-0.00014074" iyy="0.013023" iyz="4.6641e-07" izz="0.021541" />
    </inertial>
    <visual>
      <origin xyz="0.0116 0.0 0.19185" rpy="0 0 0" />
      <geometry>
        <box size="0.2144 0.3484 0.4455" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0.0116 0.0 0.19185" rpy="0 0 0" />
      <geometry>
        <box size="0.2144 0.3484 0.4455" />
      </geometry>
    </collision>
  </link>
  <link name="imu_torso_link">
    <inertial>
      <origin xyz="0.0015967 1.8922e-09 1.3911e-09" rpy="0 0 0" />
      <mass value="0.00069659" />
      <inertia ixx="2.6571e-08" ixy="3.1796e-15" ixz="2.4286e-15" iyy="1.1719e-08" iyz="5.6795e-15" izz="1.5994e-08" />
    </inertial>
  </link>
  <link name="head_link">
    <inertial>
      <origin xyz="-0.012763 1.3354e-06 0.056558" rpy="0 0 0" />
      <mass value="3.3054" />
      <inertia ixx="0.012187" ixy="4.2003e-08" ixz="0.0001377" iyy="0.010358" iyz="9.4374e-08" izz="0.014614" />
    </inertial>
  </link>
  <link name="camera_head_left_link">
    <inertial>
      <origin xyz="0.00032328 -4.8468e-10 -0.021988" rpy="0 0 0" />
      <mass value="0.05" />
      <inertia ixx="4.5446e-06" ixy="2.0395e-08" ixz="1.6743e-07" iyy="4.61e-06" iyz="-2.5102e-13" izz="3.4117e-06" />
    </inertial>
  </link>
  <link name="camera_head_right_link">
    <inertial>
      <origin xyz="0.00032328 -4.8468e-10 -0.021988" rpy="0 0 0" />
      <mass value="0.05" />
      <inertia ixx="4.5446e-06" ixy="2.0395e-08" ixz="1.6743e-07" iyy="4.61e-06" iyz="-2.5102e-13" izz="3.4117e-06" />
    </inertial>
  </link>
  <link name="left_arm_base_link">
    <inertial>
      <origin xyz="0.00026981 0.034587 1.3734e-08" rpy="0 0 0" />
      <mass value="1.48" />
      <inertia ixx="0.0010298" ixy="5.2194e-06" ixz="-1.2182e-07" iyy="0.0014076" iyz="-3.9334e-09" izz="0.0010201" />
    </inertial>
    <visual>
      <origin xyz="0.00215 0.03675 0.0" rpy="0 0 0" />
      <geometry>
        <box size="0.1237 0.0735 0.128" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0.00215 0.03675 0.0" rpy="0 0 0" />
      <geometry>
        <box size="0.1237 0.0735 0.128" />
      </geometry>
    </collision>
  </link>
  <link name="left_arm_link1">
    <inertial>
      <origin xyz="0.00042258 0.074131 7.9156e-05" rpy="0 0 0" />
      <mass value="1.135" />
      <inertia ixx="0.00061603" ixy="-1.1635e-06" ixz="-6.9725e-07" iyy="0.00030259" iyz="-6.2894e-07" izz="0.00047136" />
    </inertial>
    <visual>
      <origin xyz="0.0005 0.06585 5e-05" rpy="0 0 0" />
      <geometry>
        <box size="0.049 0.1317 0.1007" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0.0005 0.06585 5e-05" rpy="0 0 0" />
      <geometry>
        <box size="0.049 0.1317 0.1007" />
      </geometry>
    </collision>
  </link>
  <link name="left_arm_link2">
    <inertial>
      <origin xyz="-0.026826 -0.0040392 -0.031835" rpy="0 0 0" />
      <mass value="0.92" />
      <inertia ixx="0.00037378" ixy="-7.5909e-07" ixz="2.9042e-06" iyy="0.00033872" iyz="1.2166e-05" izz="0.00032361" />
    </inertial>
    <visual>
      <origin xyz="-0.025 0.0004 -0.01925" rpy="0 0 0" />
      <geometry>
        <box size="0.1086 0.1148 0.1481" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="-0.025 0.0004 -0.01925" rpy="0 0 0" />
      <geometry>
        <box size="0.1086 0.1148 0.1481" />
      </geometry>
    </collision>
  </link>
  <link name="left_arm_link3">
    <inertial>
      <origin xyz="0.0053849 -0.00086892 -0.1126" rpy="0 0 0" />
      <mass value="1.245" />
      <inertia ixx="0.00072339" ixy="-3.3477e-06" ixz="-0.00012824" iyy="0.00073856" iyz="-8.3574e-06" izz="0.00037352" />
    </inertial>
    <visual>
      <origin xyz="0.0003 0.0 -0.10515" rpy="0 0 0" />
      <geometry>
        <box size="0.0954 0.0924 0.2539" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0.0003 0.0 -0.10515" rpy="0 0 0" />
      <geometry>
        <box size="0.0954 0.0924 0.2539" />
      </geometry>
    </collision>
  </link>
  <link name="left_arm_link4">
    <inertial>
      <origin xyz="-0.0011018 -0.036243 -0.042164" rpy="0 0 0" />
      <mass value="0.827" />
      <inertia ixx="0.00013884" ixy="7.8394e-08" ixz="3.5926e-06" iyy="0.00019751" iyz="1.4227e-06" izz="0.00010229" />
    </inertial>
    <visual>
      <origin xyz="0.0007 -0.03505 -0.03925" rpy="0 0 0" />
      <geometry>
        <box size="0.0854 0.0897 0.1505" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0.0007 -0.03505 -0.03925" rpy="0 0 0" />
      <geometry>
        <box size="0.0854 0.0897 0.1505" />
      </geometry>
    </collision>
  </link>
  <link name="left_arm_link5">
    <inertial>
      <origin xyz="3.7881e-07 -0.0028035 -0.062981" rpy="0 0 0" />
      <mass value="0.939" />
      <inertia ixx="0.00070496" ixy="1.4329e-08" ixz="-2.9036e-09" iyy="0.00067006" iyz="-5.1951e-05" izz="0.00032998" />
    </inertial>
    <visual>
      <origin xyz="0.0 -0.0005 -0.0783" rpy="0 0 0" />
      <geometry>
        <box size="0.0816 0.0826 0.2166" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0.0 -0.0005 -0.0783" rpy="0 0 0" />
      <geometry>
        <box size="0.0816 0.0826 0.2166" />
      </geometry>
    </collision>
  </link>
  <link name="left_arm_link6">
    <inertial>
      <origin xyz="0.0017919 0.027487 0.00025471" rpy="0 0 0" />
      <mass value="0.527" />
      <inertia ixx="8.5442e-05" ixy="-1.5351e-07" ixz="8.3797e-07" iyy="8.1186e-05" iyz="-2.1972e-08" izz="8.2736e-05" />
    </inertial>
    <visual>
      <origin xyz="0.00025 0.02425 0.0" rpy="0 0 0" />
      <geometry>
        <box size="0.0585 0.0635 0.059" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0.00025 0.02425 0.0" rpy="0 0 0" />
      <geometry>
        <box size="0.0585 0.0635 0.059" />
      </geometry>
    </collision>
  </link>
  <link name="left_arm_link7">
    <inertial>
      <origin xyz="-0.022945 8.4007e-07 -0.056525" rpy="0 0 0" />
      <mass value="0.185" />
      <inertia ixx="4.2564e-05" ixy="-2.1577e-09" ixz="-6.9368e-06" iyy="4.5515e-05" iyz="-1.9389e-09" izz="4.7946e-05" />
    </inertial>
    <visual>
      <origin xyz="-0.024 0.0 -0.0342" rpy="0 0 0" />
      <geometry>
        <box size="0.069 0.06 0.1146" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="-0.024 0.0 -0.0342" rpy="0 0 0" />
      <geometry>
        <box size="0.069 0.06 0.1146" />
      </geometry>
    </collision>
  </link>
  <link name="left_gripper_link">
    <inertial>
      <origin xyz="-2.2589e-07 -5.2175e-08 0.031107" rpy="0 0 0" />
      <mass value="0.24625" />
      <inertia ixx="0.00016511" ixy="9.5318e-07" ixz="5.0942e-10" iyy="9.8651e-05" iyz="-1.8604e-10" izz="0.00017588" />
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.03835" rpy="0 0 0" />
      <geometry>
        <box size="0.06 0.1084 0.0767" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.03835" rpy="0 0 0" />
      <geometry>
        <box size="0.06 0.1084 0.0767" />
      </geometry>
    </collision>
  </link>
  <link name="left_D405_link">
    <inertial>
      <origin xyz="0.0090471 0.015519 -0.008196" rpy="0 0 0" />
      <mass value="0.175" />
      <inertia ixx="2.7808e-05" ixy="-4.088e-10" ixz="1.5055e-08" iyy="2.1895e-05" iyz="-3.7327e-06" izz="2.0771e-05" />
    </inertial>
  </link>
  <link name="left_gripper_finger_link1">
    <inertial>
      <origin xyz="0.0056571 -0.015027 0.01959" rpy="0 0 0" />
      <mass value="0.020196" />
      <inertia ixx="6.4827e-06" ixy="7.3969e-08" ixz="-4.4977e-08" iyy="5.7129e-06" iyz="-3.9973e-07" izz="2.4057e-06" />
    </inertial>
    <visual>
      <origin xyz="0.0047 -0.03005 0.0045" rpy="0 0 0" />
      <geometry>
        <box size="0.0376 0.0697 0.092" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0.0047 -0.03005 0.0045" rpy="0 0 0" />
      <geometry>
        <box size="0.0376 0.0697 0.092" />
      </geometry>
    </collision>
  </link>
  <link name="left_gripper_finger_link2">
    <inertial>
      <origin xyz="-0.0056573 0.015027 0.01959" rpy="0 0 0" />
      <mass value="0.020196" />
      <inertia ixx="6.4827e-06" ixy="7.3965e-08" ixz="4.5014e-08" iyy="5.7129e-06" iyz="3.9974e-07" izz="2.4057e-06" />
    </inertial>
    <visual>
      <origin xyz="-0.0047 0.03005 0.0045" rpy="0 0 0" />
      <geometry>
        <box size="0.0376 0.0697 0.092" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="-0.0047 0.03005 0.0045" rpy="0 0 0" />
      <geometry>
        <box size="0.0376 0.0697 0.092" />
      </geometry>
    </collision>
  </link>
  <link name="right_arm_base_link">
    <inertial>
      <origin xyz="-0.00026981 -0.034587 -3.669e-08" rpy="0 0 0" />
      <mass value="1.48" />
      <inertia ixx="0.0010298" ixy="5.2194e-06" ixz="1.2188e-07" iyy="0.0014076" iyz="5.1015e-09" izz="0.0010201" />
    </inertial>
    <visual>
      <origin xyz="-0.00215 -0.03675 0.0" rpy="0 0 0" />
      <geometry>
        <box size="0.1237 0.0735 0.128" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="-0.00215 -0.03675 0.0" rpy="0 0 0" />
      <geometry>
        <box size="0.1237 0.0735 0.128" />
      </geometry>
    </collision>
  </link>
  <link name="right_arm_link1">
    <inertial>
      <origin xyz="-0.00042261 -0.074132 7.8365e-05" rpy="0 0 0" />
      <mass value="1.135" />
      <inertia ixx="0.00061603" ixy="-1.1635e-06" ixz="6.9785e-07" iyy="0.00030259" iyz="6.2359e-07" izz="0.00047135" />
    </inertial>
    <visual>
      <origin xyz="-0.0005 -0.06585 5e-05" rpy="0 0 0" />
      <geometry>
        <box size="0.049 0.1317 0.1007" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="-0.0005 -0.06585 5e-05" rpy="0 0 0" />
      <geometry>
        <box size="0.049 0.1317 0.1007" />
      </geometry>
    </collision>
  </link>
  <link name="right_arm_link2">
    <inertial>
      <origin xyz="-0.022361 0.0049527 -0.032732" rpy="0 0 0" />
      <mass value="0.92" />
      <inertia ixx="0.00038179" ixy="2.6532e-07" ixz="-3.6367e-06" iyy="0.00034188" iyz="-8.4407e-06" izz="0.00032895" />
    </inertial>
    <visual>
      <origin xyz="-0.024 -0.0004 -0.01935" rpy="0 0 0" />
      <geometry>
        <box size="0.1086 0.1148 0.1483" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="-0.024 -0.0004 -0.01935" rpy="0 0 0" />
      <geometry>
        <box size="0.1086 0.1148 0.1483" />
      </geometry>
    </collision>
  </link>
  <link name="right_arm_link3">
    <inertial>
      <origin xyz="0.0053839 -0.00087109 -0.11261" rpy="0 0 0" />
      <mass value="1.245" />
      <inertia ixx="0.00072336" ixy="-3.3628e-06" ixz="-0.00012821" iyy="0.00073854" iyz="-8.3749e-06" izz="0.00037348" />
    </inertial>
    <visual>
      <origin xyz="0.0003 0.0 -0.10515" rpy="0 0 0" />
      <geometry>
        <box size="0.0954 0.0924 0.2539" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0.0003 0.0 -0.10515" rpy="0 0 0" />
      <geometry>
        <box size="0.0954 0.0924 0.2539" />
      </geometry>
    </collision>
  </link>
  <link name="right_arm_link4">
    <inertial>
      <origin xyz="-0.00058877 -0.035687 -0.057422" rpy="0 0 0" />
      <mass value="0.827" />
      <inertia ixx="0.00016157" ixy="7.8184e-08" ixz="3.5925e-06" iyy="0.00022024" iyz="1.4211e-06" izz="0.00012683" />
    </inertial>
    <visual>
      <origin xyz="0.0007 -0.03505 -0.03925" rpy="0 0 0" />
      <geometry>
        <box size="0.0854 0.0897 0.1505" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0.0007 -0.03505 -0.03925" rpy="0 0 0" />
      <geometry>
        <box size="0.0854 0.0897 0.1505" />
      </geometry>
    </collision>
  </link>
  <link name="right_arm_link5">
    <inertial>
      <origin xyz="-2.2815e-07 0.0031762 -0.07334" rpy="0 0 0" />
      <mass value="0.63" />
      <inertia ixx="0.00069134" ixy="1.4191e-08" ixz="3.837e-09" iyy="0.00065644" iyz="5.1952e-05" izz="0.00031157" />
    </inertial>
    <visual>
      <origin xyz="0.0 0.0005 -0.09325" rpy="0 0 0" />
      <geometry>
        <box size="0.0816 0.0826 0.1865" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0005 -0.09325" rpy="0 0 0" />
      <geometry>
        <box size="0.0816 0.0826 0.1865" />
      </geometry>
    </collision>
  </link>
  <link name="right_arm_link6">
    <inertial>
      <origin xyz="0.0017914 -0.027486 0.00025485" rpy="0 0 0" />
      <mass value="0.527" />
      <inertia ixx="8.5442e-05" ixy="1.5357e-07" ixz="8.3693e-07" iyy="8.1185e-05" iyz="2.2221e-08" izz="8.2736e-05" />
    </inertial>
    <visual>
      <origin xyz="0.00025 -0.02425 0.0" rpy="0 0 0" />
      <geometry>
        <box size="0.0585 0.0635 0.059" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0.00025 -0.02425 0.0" rpy="0 0 0" />
      <geometry>
        <box size="0.0585 0.0635 0.059" />
      </geometry>
    </collision>
  </link>
  <link name="right_arm_link7">
    <inertial>
      <origin xyz="-0.022945 2.2938e-07 -0.056523" rpy="0 0 0" />
      <mass value="0.185" />
      <inertia ixx="7.8535e-05" ixy="-9.5509e-10" ixz="-2.8712e-05" iyy="9.467e-05" iyz="9.104e-11" izz="6.1128e-05" />
    </inertial>
    <visual>
      <origin xyz="-0.024 5e-05 -0.0342" rpy="0 0 0" />
      <geometry>
        <box size="0.069 0.0599 0.1146" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="-0.024 5e-05 -0.0342" rpy="0 0 0" />
      <geometry>
        <box size="0.069 0.0599 0.1146" />
      </geometry>
    </collision>
  </link>
  <link name="right_gripper_link">
    <inertial>
      <origin xyz="-2.2589e-07 -5.2175e-08 0.031107" rpy="0 0 0" />
      <mass value="0.24625" />
      <inertia ixx="0.00016511" ixy="9.5318e-07" ixz="5.0942e-10" iyy="9.8651e-05" iyz="-1.8604e-10" izz="0.00017588" />
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.03835" rpy="0 0 0" />
      <geometry>
        <box size="0.06 0.1084 0.0767" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.03835" rpy="0 0 0" />
      <geometry>
        <box size="0.06 0.1084 0.0767" />
      </geometry>
    </collision>
  </link>
  <link name="right_D405_link">
    <inertial>
      <origin xyz="0.0090471 0.015519 -0.008196" rpy="0 0 0" />
      <mass value="0.175" />
      <inertia ixx="2.7808e-05" ixy="-4.088e-10" ixz="1.5055e-08" iyy="2.1895e-05" iyz="-3.7327e-06" izz="2.0771e-05" />
    </inertial>
  </link>
  <link name="right_gripper_finger_link1">
    <inertial>
      <origin xyz="0.0056571 -0.015027 0.01959" rpy="0 0 0" />
      <mass value="0.027" />
      <inertia ixx="6.4827e-06" ixy="7.3969e-08" ixz="-4.4977e-08" iyy="5.7129e-06" iyz="-3.9973e-07" izz="2.4057e-06" />
    </inertial>
    <visual>
      <origin xyz="0.0047 -0.03005 0.0045" rpy="0 0 0" />
      <geometry>
        <box size="0.0376 0.0697 0.092" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0.0047 -0.03005 0.0045" rpy="0 0 0" />
      <geometry>
        <box size="0.0376 0.0697 0.092" />
      </geometry>
    </collision>
  </link>
  <link name="right_gripper_finger_link2">
    <inertial>
      <origin xyz="-0.0056573 0.015027 0.01959" rpy="0 0 0" />
      <mass value="0.027" />
      <inertia ixx="6.4827e-06" ixy="7.3965e-08" ixz="4.5014e-08" iyy="5.7129e-06" iyz="3.9974e-07" izz="2.4057e-06" />
    </inertial>
    <visual>
      <origin xyz="-0.0047 0.03005 0.0045" rpy="0 0 0" />
      <geometry>
        <box size="0.0376 0.0697 0.092" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="-0.0047 0.03005 0.0045" rpy="0 0 0" />
      <geometry>
        <box size="0.0376 0.0697 0.092" />
      </geometry>
    </collision>
  </link>
  <joint name="steer_motor_joint1" type="revolute">
    <origin xyz="0.16897 0.28 0.16415" rpy="0.0 0.0 0.0" />
    <parent link="base_link" />
    <child link="steer_motor_link1" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-3.1416" upper="3.1416" effort="50.0" velocity="20.0" />
  </joint>
  <joint name="wheel_motor_joint1" type="continuous">
    <origin xyz="0.0 0.0 -0.09415" rpy="0.0 0.0 0.0" />
    <parent link="steer_motor_link1" />
    <child link="wheel_motor_link1" />
    <axis xyz="0.0 1.0 0.0" />
  </joint>
  <joint name="steer_motor_joint2" type="revolute">
    <origin xyz="0.16897 -0.28 0.16415" rpy="0.0 0.0 0.0" />
    <parent link="base_link" />
    <child link="steer_motor_link2" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-3.1416" upper="3.1416" effort="50.0" velocity="20.0" />
  </joint>
  <joint name="wheel_motor_joint2" type="continuous">
    <origin xyz="0.0 0.0 -0.09415" rpy="0.0 0.0 0.0" />
    <parent link="steer_motor_link2" />
    <child link="wheel_motor_link2" />
    <axis xyz="0.0 1.0 0.0" />
  </joint>
  <joint name="steer_motor_joint3" type="revolute">
    <origin xyz="-0.32703 0.0 0.16415" rpy="0.0 0.0 0.0" />
    <parent link="base_link" />
    <child link="steer_motor_link3" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-3.1416" upper="3.1416" effort="50.0" velocity="20.0" />
  </joint>
  <joint name="wheel_motor_joint3" type="continuous">
    <origin xyz="0.0 0.0 -0.09415" rpy="0.0 0.0 0.0" />
    <parent link="steer_motor_link3" />
    <child link="wheel_motor_link3" />
    <axis xyz="0.0 1.0 0.0" />
  </joint>
  <joint name="camera_chassis_front_left_joint" type="fixed">
    <origin xyz="0.211 0.1327 0.25265" rpy="-1.5708 0.0 -1.5708" />
    <parent link="base_link" />
    <child link="camera_chassis_front_left_link" />
  </joint>
  <joint name="camera_chassis_front_right_joint" type="fixed">
    <origin xyz="0.211 -0.1327 0.25265" rpy="-1.5708 0.0 -1.5708" />
    <parent link="base_link" />
    <child link="camera_chassis_front_right_link" />
  </joint>
  <joint name="camera_chassis_left_joint" type="fixed">
    <origin xyz="-0.017532 0.32353 0.25265" rpy="-1.5708 0.0 0.0" />
    <parent link="base_link" />
    <child link="camera_chassis_left_link" />
  </joint>
  <joint name="camera_chassis_right_joint" type="fixed">
    <origin xyz="-0.017532 -0.32353 0.25265" rpy="-1.5708 0.0 3.1416" />
    <parent link="base_link" />
    <child link="camera_chassis_right_link" />
  </joint>
  <joint name="camera_chassis_rear_joint" type="fixed">
    <origin xyz="-0.36106 0.0 0.26465" rpy="-1.5708 0.0 1.5708" />
    <parent link="base_link" />
    <child link="camera_chassis_rear_link" />
  </joint>
  <joint name="lidar_chassis_left_joint" type="fixed">
    <origin xyz="0.15711 0.26215 0.29465" rpy="0.0 0.0 0.0" />
    <parent link="base_link" />
    <child link="lidar_chassis_left_link" />
  </joint>
  <joint name="imu_chassis_joint" type="fixed">
    <origin xyz="0.0018377 0.0 0.25135" rpy="0.0 0.0 0.0" />
    <parent link="base_link" />
    <child link="imu_chassis_link" />
  </joint>
  <joint name="torso_joint1" type="revolute">
    <origin xyz="-0.079032 0.0 0.34865" rpy="0.0 0.0 0.0" />
    <parent link="base_link" />
    <child link="torso_link1" />
    <axis xyz="0.0 1.0 0.0" />
    <limit lower="-1.1345" upper="1.8326" effort="100.0" velocity="2.5" />
  </joint>
  <joint name="torso_joint2" type="revolute">
    <origin xyz="0.0 0.0 0.4" rpy="0.0 0.0 0.0" />
    <parent link="torso_link1" />
    <child link="torso_link2" />
    <axis xyz="0.0 1.0 0.0" />
    <limit lower="-2.7925" upper="2.5307" effort="100.0" velocity="2.5" />
  </joint>
  <joint name="torso_joint3" type="revolute">
    <origin xyz="0.0 0.0001005 0.3" rpy="0.0 0.0 0.0" />
    <parent link="torso_link2" />
    <child link="torso_link3" />
    <axis xyz="0.0 -1.0 0.0" />
    <limit lower="-1.8326" upper="1.5708" effort="100.0" velocity="2.5" />
  </joint>
  <joint name="torso_joint4" type="revolute">
    <origin xyz="0.0 -0.00010015 0.09962" rpy="0.0 0.0 0.0" />
    <parent link="torso_link3" />
    <child link="torso_link4" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-3.0543" upper="3.0543" effort="100.0" velocity="2.5" />
  </joint>
  <joint name="imu_torso_joint" type="fixed">
    <origin xyz="0.038399 -0.00074199 0.23026" rpy="0.0 0.0 0.0" />
    <parent link="torso_link4" />
    <child link="imu_torso_link" />
  </joint>
  <joint name="head_joint" type="fixed">
    <origin xyz="-0.0015468 0.0 0.42653" rpy="0.0 0.17453 0.0" />
    <parent link="torso_link4" />
    <child link="head_link" />
  </joint>
  <joint name="camera_head_left_joint" type="fixed">
    <origin xyz="0.055442 0.06 0.060701" rpy="-1.7453 0.0 -1.5708" />
    <parent link="head_link" />
    <child link="camera_head_left_link" />
  </joint>
  <joint name="camera_head_right_joint" type="fixed">
    <origin xyz="0.055442 -0.06 0.060701" rpy="-1.7453 0.0 -1.5708" />
    <parent link="head_link" />
    <child link="camera_head_right_link" />
  </joint>
  <joint name="left_arm_base_joint" type="fixed">
    <origin xyz="-0.00048618 0.097234 0.30302" rpy="0.0 0.0 0.0" />
    <parent link="torso_link4" />
    <child link="left_arm_base_link" />
  </joint>
  <joint name="left_arm_joint1" type="revolute">
    <origin xyz="0.0 0.0735 0.0" rpy="0.0 0.0 0.0" />
    <parent link="left_arm_base_link" />
    <child link="left_arm_link1" />
    <axis xyz="0.0 1.0 0.0" />
    <limit lower="-4.4506" upper="1.309" effort="55.0" velocity="7.1209" />
  </joint>
  <joint name="left_arm_joint2" type="revolute">
    <origin xyz="0.025012 0.081265 0.0" rpy="0.0 0.0 0.0" />
    <parent link="left_arm_link1" />
    <child link="left_arm_link2" />
    <axis xyz="1.0 0.0 0.0" />
    <limit lower="-0.1745" upper="3.1416" effort="55.0" velocity="7.1209" />
  </joint>
  <joint name="left_arm_joint3" type="revolute">
    <origin xyz="-0.025012 0.0 -0.1155" rpy="0.0 0.0 0.0" />
    <parent link="left_arm_link2" />
    <child link="left_arm_link3" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-2.356196" upper="2.356196" effort="25.0" velocity="8.3776" />
  </joint>
  <joint name="left_arm_joint4" type="revolute">
    <origin xyz="0.0 0.035065 -0.1945" rpy="0.0 0.0 0.0" />
    <parent link="left_arm_link3" />
    <child link="left_arm_link4" />
    <axis xyz="0.0 1.0 0.0" />
    <limit lower="-2.0944" upper="0.3491" effort="25.0" velocity="8.3776" />
  </joint>
  <joint name="left_arm_joint5" type="revolute">
    <origin xyz="0.0 -0.035065 -0.095" rpy="0.0 0.0 0.0" />
    <parent link="left_arm_link4" />
    <child link="left_arm_link5" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-2.356196" upper="2.356196" effort="18.0" velocity="10.472" />
  </joint>
  <joint name="left_arm_joint6" type="revolute">
    <origin xyz="0.0 -0.028 -0.16305" rpy="0.0 0.0 0.0" />
    <parent link="left_arm_link5" />
    <child link="left_arm_link6" />
    <axis xyz="0.0 1.0 0.0" />
    <limit lower="-1.047198" upper="1.047198" effort="18.0" velocity="10.472" />
  </joint>
  <joint name="left_arm_joint7" type="revolute">
    <origin xyz="0.0295 0.028 0.0" rpy="0.0 0.0 0.0" />
    <parent link="left_arm_link6" />
    <child link="left_arm_link7" />
    <axis xyz="1.0 0.0 0.0" />
    <limit lower="-1.5708" upper="1.5708" effort="18.0" velocity="10.472" />
  </joint>
  <joint name="left_gripper_joint" type="fixed">
    <origin xyz="-0.0295 0.0 -0.16065" rpy="0.0 0.0 0.0" />
    <parent link="left_arm_link7" />
    <child link="left_gripper_link" />
  </joint>
  <joint name="left_D405_joint" type="fixed">
    <origin xyz="0.074703 0.009582 0.019134" rpy="2.4435 0.0 -1.563" />
    <parent link="left_gripper_link" />
    <child link="left_D405_link" />
  </joint>
  <joint name="left_gripper_finger_joint1" type="prismatic">
    <origin xyz="-8.8709e-05 0.013453 -0.03689" rpy="0.0 0.0 0.0" />
    <parent link="left_gripper_link" />
    <child link="left_gripper_finger_link1" />
    <axis xyz="0.0 1.0 0.0" />
    <limit lower="0.0" upper="0.05" effort="100.0" velocity="0.25" />
  </joint>
  <joint name="left_gripper_finger_joint2" type="prismatic">
    <origin xyz="8.9046e-05 -0.013453 -0.03689" rpy="0.0 0.0 0.0" />
    <parent link="left_gripper_link" />
    <child link="left_gripper_finger_link2" />
    <axis xyz="0.0 1.0 0.0" />
    <limit lower="-0.05" upper="0.0" effort="100.0" velocity="0.25" />
  </joint>
  <joint name="right_arm_base_joint" type="fixed">
    <origin xyz="-0.00048706 -0.097236 0.30302" rpy="0.0 0.0 0.0" />
    <parent link="torso_link4" />
    <child link="right_arm_base_link" />
  </joint>
  <joint name="right_arm_joint1" type="revolute">
    <origin xyz="0.0 -0.0735 0.0" rpy="0.0 0.0 0.0" />
    <parent link="right_arm_base_link" />
    <child link="right_arm_link1" />
    <axis xyz="0.0 1.0 0.0" />
    <limit lower="-4.4506" upper="1.309" effort="55.0" velocity="7.1209" />
  </joint>
  <joint name="right_arm_joint2" type="revolute">
    <origin xyz="0.023988 -0.081265 0.0" rpy="0.0 0.0 0.0" />
    <parent link="right_arm_link1" />
    <child link="right_arm_link2" />
    <axis xyz="1.0 0.0 0.0" />
    <limit lower="-3.1416" upper="0.1745" effort="55.0" velocity="7.1209" />
  </joint>
  <joint name="right_arm_joint3" type="revolute">
    <origin xyz="-0.023988 0.0 -0.1155" rpy="0.0 0.0 0.0" />
    <parent link="right_arm_link2" />
    <child link="right_arm_link3" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-2.356196" upper="2.356196" effort="25.0" velocity="8.3776" />
  </joint>
  <joint name="right_arm_joint4" type="revolute">
    <origin xyz="0.0 0.035058 -0.1945" rpy="0.0 0.0 0.0" />
    <parent link="right_arm_link3" />
    <child link="right_arm_link4" />
    <axis xyz="0.0 1.0 0.0" />
    <limit lower="-2.0944" upper="0.3491" effort="25.0" velocity="8.3776" />
  </joint>
  <joint name="right_arm_joint5" type="revolute">
    <origin xyz="0.0 -0.035058 -0.095" rpy="0.0 0.0 0.0" />
    <parent link="right_arm_link4" />
    <child link="right_arm_link5" />
    <axis xyz="0.0 0.0 1.0" />
    <limit lower="-2.356196" upper="2.356196" effort="18.0" velocity="10.472" />
  </joint>
  <joint name="right_arm_joint6" type="revolute">
    <origin xyz="0.0 0.028001 -0.16305" rpy="0.0 0.0 0.0" />
    <parent link="right_arm_link5" />
    <child link="right_arm_link6" />
    <axis xyz="0.0 1.0 0.0" />
    <limit lower="-1.047198" upper="1.047198" effort="18.0" velocity="10.472" />
  </joint>
  <joint name="right_arm_joint7" type="revolute">
    <origin xyz="0.0295 -0.028001 0.0" rpy="0.0 0.0 0.0" />
    <parent link="right_arm_link6" />
    <child link="right_arm_link7" />
    <axis xyz="1.0 0.0 0.0" />
    <limit lower="-1.5708" upper="1.5708" effort="18.0" velocity="10.472" />
  </joint>
  <joint name="right_gripper_joint" type="fixed">
    <origin xyz="-0.0295 0.0 -0.16065" rpy="0.0 0.0 0.0" />
    <parent link="right_arm_link7" />
    <child link="right_gripper_link" />
  </joint>
  <joint name="right_D405_joint" type="fixed">
    <origin xyz="0.074703 0.009582 0.019134" rpy="2.4435 0.0 -1.563" />
    <parent link="right_gripper_link" />
    <child link="right_D405_link" />
  </joint>
  <joint name="right_gripper_finger_joint1" type="prismatic">
    <origin xyz="-8.8709e-05 0.013453 -0.03689" rpy="0.0 0.0 0.0" />
    <parent link="right_gripper_link" />
    <child link="right_gripper_finger_link1" />
    <axis xyz="0.0 1.0 0.0" />
    <limit lower="0.0" upper="0.05" effort="100.0" velocity="0.25" />
  </joint>
  <joint name="right_gripper_finger_joint2" type="prismatic">
    <origin xyz="8.9046e-05 -0.013453 -0.03689" rpy="0.0 0.0 0.0" />
    <parent link="right_gripper_link" />
    <child link="right_gripper_finger_link2" />
    <axis xyz="0.0 1.0 0.0" />
    <limit lower="-0.05" upper="0.0" effort="100.0" velocity="0.25" />
  </joint>
</robot>
