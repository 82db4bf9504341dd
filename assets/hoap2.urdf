<?xml version="1.0"?>
<!--
  HOAP-2 (Fujitsu) humanoid: 20 revolute joints (legs 6 + 6, arms 4 + 4), base link ROOT.
  Written for the rns-control project (Reaction Null-Space controller of Okawa et al.).

  Sources of the figures
  - Tree, joint offsets and axes, masses, centres of mass, inertia tensors (about the COM) and the
    end frames RLEGEE / LLEGEE / RARMEE / LARMEE: the Choreonoid model "HOAP-2withoutsensor"
    (hinataros/V6, share/model/skeleton). The base ROOT is the waist with the torso, neck and head
    merged into one rigid body (2.1792978 kg), as in the paper.
  - Leg joint ranges and the visual layout: the Choreonoid model "hoap2prim" (same repository).
  Conventions: SI units; every link frame has its parent's orientation at zero joint angles, so all
  joint origins have rpy = 0 and the axes are the unit x / y / z of that frame. At zero angles the
  arms point forward (+x), +y is the robot's left, z is up. Joint order (the reference jointId
  order): RLEG1..6, LLEG1..6, RARM1..4, LARM1..4. Joint and child link share the reference name.

  Extension element (namespace urn:rns-control:urdf, prefix rns)
  - <rns:armature value="..."/> inside a <joint>: reflected rotor inertia of the joint's motor and
    gearbox, kg m^2 (the reference "rotorInertia": 0.0240 for hip roll and knee, 0.0187 elsewhere).
    It adds to the joint's diagonal entry of the joint-space mass matrix and nowhere else. Plain
    URDF tools ignore the element.

  Joint limits (<limit>, rad)
  - Legs: the reference "jointRange" (degrees) converted to radians. The reference gives the left
    leg the same (not mirrored) hip yaw and hip roll ranges as the right leg; kept as given.
  - Arms: the reference gives no arm ranges; chosen here so that the hanging posture
    (1.745329, 0, 0, -0.523599) and a hand raised in front of the body are well inside:
      shoulder pitch (ARM1, y): -180 .. 180 deg (hanging arms are at 100 deg; +90 deg = down)
      shoulder roll  (ARM2, z): outward 100 deg, inward 30 deg, i.e. RARM2 -100 .. 30 deg and
                                LARM2 -30 .. 100 deg (positive rotates the arm towards +y)
      upper-arm yaw  (ARM3, x): -90 .. 90 deg
      elbow          (ARM4, y): -135 .. 0 deg (negative flexes the forearm; no hyperextension)
  - effort 10 N m and velocity 6 rad/s on every joint: an envelope, not a servo rating (the
    reference has none). 10 N m is several times the largest torque the standing and wiping
    scenario needs, so it never binds in nominal operation.

  Collision geometry: only the soles. RLEGEE and LLEGEE each carry the reference foot box
  (0.098 x 0.063 x 0.01 m, hoap2prim's Collision element of the sole link), placed exactly as
  the foot visual, so its bottom face is the sole plane: x in [-0.040, 0.058] m, y in
  [-0.0315, 0.0315] m in the sole frame. The controller reads the support polygon from it;
  the plant makes its own contacts.

  Visuals
  - The primitive layout of "hoap2prim" re-expressed in these link frames (its TORSO, HEAD1 and
    HEAD2 shapes moved into ROOT). Its capsules have radius 0.0025 m, a stick figure; here a
    capsule at least 0.05 m long (limb segment, spine, bars) is a cylinder of radius 0.012 m
    between the two capsule end centres, a shorter one (bracket) a cylinder of radius 0.005 m
    with a sphere at each end. Joint housings are the reference joint cylinders scaled by 3
    (radius 0.015 m, length 0.03 m). Added for readability: a chest block, a head sphere
    (radius 0.035 m) and hand spheres (radius 0.015 m, their front point at the hand frame).
    URDF cylinders lie along their local z; the rpy of each visual origin turns z onto the
    reference capsule axis.
-->
<robot name="hoap2" xmlns:rns="urn:rns-control:urdf">

  <material name="body"><color rgba="0.78 0.78 0.8 1"/></material>
  <material name="joint"><color rgba="0.22 0.22 0.25 1"/></material>
  <material name="chest"><color rgba="0.25 0.42 0.72 1"/></material>
  <material name="hand_right"><color rgba="0.95 0.45 0.1 1"/></material>

  <!-- Base: the waist with torso, neck and head merged (rigid in the paper's model). -->
  <link name="ROOT">
    <inertial>
      <origin xyz="-0.03339952375244227 9.001779633384667e-05 0.12598499525362158" rpy="0 0 0"/>
      <mass value="2.1792978"/>
      <inertia ixx="0.0295574" ixy="-4.37461e-05" ixz="0.0176377" iyy="0.0456095" iyz="4.46169e-05" izz="0.0222955"/>
    </inertial>
    <!-- waist: hip bar and the bracket to the torso -->
    <visual>
      <origin xyz="0 0 0.03" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.012" length="0.078"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0.039 0.0225" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.015"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0.039 0.015" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0.039 0.03" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 -0.039 0.0225" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.015"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 -0.039 0.015" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 -0.039 0.03" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.017 0 0.03" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.005" length="0.034"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.034 0 0.03" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.034 0 0.0375" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.015"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.034 0 0.045" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.034 0.00875 0.045" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.005" length="0.0175"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.034 0.0175 0.045" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.034 0.0175 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.01"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.034 0.0175 0.055" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.034 0.00875 0.055" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.005" length="0.0175"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.034 0 0.055" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <!-- torso: spine and shoulder bar (torso origin at [0.034, 0, 0.055] in ROOT) -->
    <visual>
      <origin xyz="0.034 0 0.055" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.015" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0.017 0 0.055" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.005" length="0.034"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.055" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.1405" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.171"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.145" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.012" length="0.159"/></geometry>
      <material name="body"/>
    </visual>
    <!-- chest block (visual only, not in the reference): makes the torso readable -->
    <visual>
      <origin xyz="-0.02 0 0.135" rpy="0 0 0"/>
      <geometry><box size="0.08 0.13 0.14"/></geometry>
      <material name="chest"/>
    </visual>
    <!-- neck (neck pan joint housing at [0, 0, 0.226] in ROOT) -->
    <visual>
      <origin xyz="0 0 0.226" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0 0.004 0.226" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.005" length="0.008"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.226" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0.008 0.226" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.004 0.008 0.226" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.005" length="0.008"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.008 0.008 0.226" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.008 0.004 0.226" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.005" length="0.008"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.008 0 0.226" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.008 0 0.226" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.015" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
    <!-- head: a sphere of radius 0.035 m resting on the neck -->
    <visual>
      <origin xyz="0.008 0 0.256" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
      <material name="body"/>
    </visual>
  </link>

  <joint name="RLEG1" type="revolute">
    <parent link="ROOT"/>
    <child link="RLEG1"/>
    <origin xyz="0 -0.039 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.570796" upper="0.523599" effort="10" velocity="6"/>
    <rns:armature value="0.0187"/>
  </joint>
  <link name="RLEG1">
    <inertial>
      <origin xyz="0.00383869 4.05183e-10 0.0219162" rpy="0 0 0"/>
      <mass value="0.039388"/>
      <inertia ixx="9.5769e-06" ixy="-2.48926e-12" ixz="1.29806e-06" iyy="2.77458e-05" iyz="1.0806e-12" izz="2.37104e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0.01375 0 0.015" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.005" length="0.0275"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.0275 0 0.015" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.0275 0 0.0075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.015"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.0275 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
  </link>

  <joint name="RLEG2" type="revolute">
    <parent link="RLEG1"/>
    <child link="RLEG2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.523599" upper="0.261799" effort="10" velocity="6"/>
    <rns:armature value="0.024"/>
  </joint>
  <link name="RLEG2">
    <inertial>
      <origin xyz="0.0034717 -0.00050103 -0.00328966" rpy="0 0 0"/>
      <mass value="0.172696"/>
      <inertia ixx="4.51904e-05" ixy="-3.28855e-07" ixz="1.01226e-06" iyy="5.5582e-05" iyz="6.18885e-07" izz="6.31338e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.0275 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.015" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0.01875 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.005" length="0.0175"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.0275 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.01 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.01 -0.00875 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.005" length="0.0175"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.01 -0.0175 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.005 -0.0175 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.005" length="0.01"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 -0.0175 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 -0.00875 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.005" length="0.0175"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
  </link>

  <joint name="RLEG3" type="revolute">
    <parent link="RLEG2"/>
    <child link="RLEG3"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.413717" upper="1.22173" effort="10" velocity="6"/>
    <rns:armature value="0.0187"/>
  </joint>
  <link name="RLEG3">
    <inertial>
      <origin xyz="0.0075828 -0.00142801 -0.0718179" rpy="0 0 0"/>
      <mass value="0.438575"/>
      <inertia ixx="0.000472676" ixy="-9.52495e-06" ixz="1.44579e-05" iyy="0.000435755" iyz="1.3233e-05" izz="0.000231713"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.015" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.09"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 -0.00875 -0.09" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.005" length="0.0175"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 -0.0175 -0.09" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.09" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 -0.0175 -0.095" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.01"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 -0.0175 -0.1" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 -0.00875 -0.1" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.005" length="0.0175"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
  </link>

  <joint name="RLEG4" type="revolute">
    <parent link="RLEG3"/>
    <child link="RLEG4"/>
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.251475" effort="10" velocity="6"/>
    <rns:armature value="0.024"/>
  </joint>
  <link name="RLEG4">
    <inertial>
      <origin xyz="0.011724 -0.00282151 -0.0429165" rpy="0 0 0"/>
      <mass value="0.285982"/>
      <inertia ixx="0.000295317" ixy="-8.29468e-06" ixz="-3.29998e-06" iyy="0.000225932" iyz="4.55079e-06" izz="0.000184076"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.015" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.04125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.0825"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 -0.01375 -0.0825" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.005" length="0.0275"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 -0.0275 -0.0825" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.0825" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 -0.0275 -0.09125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.0175"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 -0.0275 -0.1" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
  </link>

  <joint name="RLEG5" type="revolute">
    <parent link="RLEG4"/>
    <child link="RLEG5"/>
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.047198" upper="1.047198" effort="10" velocity="6"/>
    <rns:armature value="0.0187"/>
  </joint>
  <link name="RLEG5">
    <inertial>
      <origin xyz="0.00465209 -0.000732177 0.00324289" rpy="0 0 0"/>
      <mass value="0.171128"/>
      <inertia ixx="4.59388e-05" ixy="-5.54424e-07" ixz="-4.08202e-07" iyy="5.11179e-05" iyz="-7.20727e-08" izz="5.94587e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.0275 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.015" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0 -0.01875 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.005" length="0.0175"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 -0.0275 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 -0.01 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="-0.00875 -0.01 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.005" length="0.0175"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="-0.0175 -0.01 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="-0.0175 -0.005 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.005" length="0.01"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="-0.0175 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="-0.00875 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.005" length="0.0175"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
  </link>

  <joint name="RLEG6" type="revolute">
    <parent link="RLEG5"/>
    <child link="RLEG6"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.418879" upper="0.418879" effort="10" velocity="6"/>
    <rns:armature value="0.0187"/>
  </joint>
  <link name="RLEG6">
    <inertial>
      <origin xyz="0.00382498 -7.8596e-05 -0.0248732" rpy="0 0 0"/>
      <mass value="0.136753"/>
      <inertia ixx="5.97968e-05" ixy="-3.80602e-07" ixz="1.70683e-05" iyy="0.000139643" iyz="7.14057e-08" izz="0.000155016"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.015" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.0135" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.027"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.027" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
  </link>

  <!-- sole frame: 0.037 m below the ankle roll axis -->
  <joint name="RLEGEE" type="fixed">
    <parent link="RLEG6"/>
    <child link="RLEGEE"/>
    <origin xyz="0 0 -0.037" rpy="0 0 0"/>
  </joint>
  <link name="RLEGEE">
    <!-- foot plate 0.098 x 0.063 x 0.01 m, its underside in the sole plane (reference box, rotated 90 deg about y) -->
    <visual>
      <origin xyz="0.009 0 0.005" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.01 0.063 0.098"/></geometry>
      <material name="body"/>
    </visual>
    <!-- the sole: the same box; its bottom face (z = 0 in this frame) is the support polygon -->
    <collision>
      <origin xyz="0.009 0 0.005" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.01 0.063 0.098"/></geometry>
    </collision>
  </link>

  <joint name="LLEG1" type="revolute">
    <parent link="ROOT"/>
    <child link="LLEG1"/>
    <origin xyz="0 0.039 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.570796" upper="0.523599" effort="10" velocity="6"/>
    <rns:armature value="0.0187"/>
  </joint>
  <link name="LLEG1">
    <inertial>
      <origin xyz="0.00383869 4.05183e-10 0.0219162" rpy="0 0 0"/>
      <mass value="0.039388"/>
      <inertia ixx="9.5769e-06" ixy="-2.48926e-12" ixz="1.29805e-06" iyy="2.77458e-05" iyz="1.0806e-12" izz="2.37104e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0.01375 0 0.015" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.005" length="0.0275"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.0275 0 0.015" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.0275 0 0.0075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.015"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.0275 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
  </link>

  <joint name="LLEG2" type="revolute">
    <parent link="LLEG1"/>
    <child link="LLEG2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.523599" upper="0.261799" effort="10" velocity="6"/>
    <rns:armature value="0.024"/>
  </joint>
  <link name="LLEG2">
    <inertial>
      <origin xyz="0.0034717 0.000632384 -0.00328965" rpy="0 0 0"/>
      <mass value="0.172696"/>
      <inertia ixx="4.51248e-05" ixy="3.50678e-07" ixz="1.01227e-06" iyy="5.5582e-05" iyz="-2.93348e-07" izz="6.30681e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.0275 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.015" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0.01875 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.005" length="0.0175"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.0275 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.01 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.01 0.00875 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.005" length="0.0175"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.01 0.0175 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.005 0.0175 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.005" length="0.01"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0.0175 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0.00875 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.005" length="0.0175"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
  </link>

  <joint name="LLEG3" type="revolute">
    <parent link="LLEG2"/>
    <child link="LLEG3"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.413717" upper="1.22173" effort="10" velocity="6"/>
    <rns:armature value="0.0187"/>
  </joint>
  <link name="LLEG3">
    <inertial>
      <origin xyz="0.00757808 0.00134158 -0.0719284" rpy="0 0 0"/>
      <mass value="0.438537"/>
      <inertia ixx="0.000473478" ixy="1.0435e-05" ixz="1.49663e-05" iyy="0.000436352" iyz="-1.45158e-05" izz="0.000231801"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.015" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.09"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0.00875 -0.09" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.005" length="0.0175"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.09" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0.0175 -0.09" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0.0175 -0.095" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.01"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0.0175 -0.1" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0.00875 -0.1" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.005" length="0.0175"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
  </link>

  <joint name="LLEG4" type="revolute">
    <parent link="LLEG3"/>
    <child link="LLEG4"/>
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.251475" effort="10" velocity="6"/>
    <rns:armature value="0.024"/>
  </joint>
  <link name="LLEG4">
    <inertial>
      <origin xyz="0.0117224 0.00297258 -0.0429459" rpy="0 0 0"/>
      <mass value="0.285827"/>
      <inertia ixx="0.000291216" ixy="8.3792e-06" ixz="-2.84645e-06" iyy="0.00022281" iyz="-4.79234e-06" izz="0.000182049"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.015" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.04125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.0825"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0.01375 -0.0825" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.005" length="0.0275"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.0825" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0.0275 -0.0825" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0.0275 -0.09125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.0175"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0.0275 -0.1" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
  </link>

  <joint name="LLEG5" type="revolute">
    <parent link="LLEG4"/>
    <child link="LLEG5"/>
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.047198" upper="1.047198" effort="10" velocity="6"/>
    <rns:armature value="0.0187"/>
  </joint>
  <link name="LLEG5">
    <inertial>
      <origin xyz="0.0046521 0.000781358 0.00324289" rpy="0 0 0"/>
      <mass value="0.171128"/>
      <inertia ixx="4.59261e-05" ixy="6.5051e-07" ixz="-4.08202e-07" iyy="5.11179e-05" iyz="4.99529e-07" izz="5.94459e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0.0275 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.015" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0 0.01875 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.005" length="0.0175"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0.01 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0.0275 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="-0.00875 0.01 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.005" length="0.0175"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="-0.0175 0.01 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="-0.0175 0.005 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.005" length="0.01"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="-0.0175 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="-0.00875 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.005" length="0.0175"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
  </link>

  <joint name="LLEG6" type="revolute">
    <parent link="LLEG5"/>
    <child link="LLEG6"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.418879" upper="0.418879" effort="10" velocity="6"/>
    <rns:armature value="0.0187"/>
  </joint>
  <link name="LLEG6">
    <inertial>
      <origin xyz="0.00382498 -7.8596e-05 -0.0248732" rpy="0 0 0"/>
      <mass value="0.136753"/>
      <inertia ixx="5.97968e-05" ixy="-3.80602e-07" ixz="1.70683e-05" iyy="0.000139643" iyz="7.14057e-08" izz="0.000155016"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.015" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.0135" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.027"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.027" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
  </link>

  <!-- sole frame: 0.037 m below the ankle roll axis -->
  <joint name="LLEGEE" type="fixed">
    <parent link="LLEG6"/>
    <child link="LLEGEE"/>
    <origin xyz="0 0 -0.037" rpy="0 0 0"/>
  </joint>
  <link name="LLEGEE">
    <!-- foot plate 0.098 x 0.063 x 0.01 m, its underside in the sole plane (reference box, rotated 90 deg about y) -->
    <visual>
      <origin xyz="0.009 0 0.005" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.01 0.063 0.098"/></geometry>
      <material name="body"/>
    </visual>
    <!-- the sole: the same box; its bottom face (z = 0 in this frame) is the support polygon -->
    <collision>
      <origin xyz="0.009 0 0.005" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.01 0.063 0.098"/></geometry>
    </collision>
  </link>

  <joint name="RARM1" type="revolute">
    <parent link="ROOT"/>
    <child link="RARM1"/>
    <origin xyz="0 -0.0995 0.145" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141593" upper="3.141593" effort="10" velocity="6"/>
    <rns:armature value="0.0187"/>
  </joint>
  <link name="RARM1">
    <inertial>
      <origin xyz="5.69887e-05 0.0110127 -0.0359362" rpy="0 0 0"/>
      <mass value="0.199031"/>
      <inertia ixx="0.000142087" ixy="-7.51591e-08" ixz="5.7584e-08" iyy="0.000117938" iyz="-3.3901e-05" izz="6.52462e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0.02 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.015" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0 0.02 -0.00875" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.0175"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0.02 -0.0175" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0.02 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0.01 -0.0175" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.005" length="0.02"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.0175" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.00875" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.0175"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
  </link>

  <joint name="RARM2" type="revolute">
    <parent link="RARM1"/>
    <child link="RARM2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.745329" upper="0.523599" effort="10" velocity="6"/>
    <rns:armature value="0.0187"/>
  </joint>
  <link name="RARM2">
    <inertial>
      <origin xyz="0.00991178 -1.0018e-05 -0.00228432" rpy="0 0 0"/>
      <mass value="0.201439"/>
      <inertia ixx="0.000135628" ixy="-2.71682e-07" ixz="1.53672e-05" iyy="0.000153251" iyz="2.07022e-07" izz="7.07822e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0.01 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.005" length="0.02"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
  </link>

  <joint name="RARM3" type="revolute">
    <parent link="RARM2"/>
    <child link="RARM3"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.570796" upper="1.570796" effort="10" velocity="6"/>
    <rns:armature value="0.0187"/>
  </joint>
  <link name="RARM3">
    <inertial>
      <origin xyz="0.0686287 0.00296507 7.84674e-05" rpy="0 0 0"/>
      <mass value="0.220645"/>
      <inertia ixx="5.65823e-05" ixy="8.27732e-07" ixz="-1.85832e-08" iyy="0.000109558" iyz="-9.41629e-08" izz="0.000122386"/>
    </inertial>
    <visual>
      <origin xyz="0.02 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.015" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0.02 0 -0.005" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.01"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.02 0 -0.01" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.0275 0 -0.01" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.005" length="0.015"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.035 0 -0.01" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.035 0 -0.005" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.01"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.035 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.068 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.012" length="0.066"/></geometry>
      <material name="body"/>
    </visual>
  </link>

  <joint name="RARM4" type="revolute">
    <parent link="RARM3"/>
    <child link="RARM4"/>
    <origin xyz="0.101 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.356194" upper="0" effort="10" velocity="6"/>
    <rns:armature value="0.0187"/>
  </joint>
  <link name="RARM4">
    <inertial>
      <origin xyz="0.0462381 0.00506259 -0.00529589" rpy="0 0 0"/>
      <mass value="0.167552"/>
      <inertia ixx="3.4078e-05" ixy="1.85149e-05" ixz="-2.40293e-06" iyy="0.000270963" iyz="-1.29926e-06" izz="0.000280658"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.015" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0 -0.0075 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.005" length="0.015"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 -0.015 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.005 -0.015 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.005" length="0.01"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.01 -0.015 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.01 -0.0075 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.005" length="0.015"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.01 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.059875 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.012" length="0.09975"/></geometry>
      <material name="body"/>
    </visual>
  </link>

  <!-- right hand frame: 0.1122 m along the forearm (reference value; NOT the left one's 0.0876) -->
  <joint name="RARMEE" type="fixed">
    <parent link="RARM4"/>
    <child link="RARMEE"/>
    <origin xyz="0.1122 0 -0.0057" rpy="0 0 0"/>
  </joint>
  <link name="RARMEE">
    <!-- hand: sphere of radius 0.015 m whose front point is the frame origin (the contact point) -->
    <visual>
      <origin xyz="-0.015 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
      <material name="hand_right"/>
    </visual>
  </link>

  <joint name="LARM1" type="revolute">
    <parent link="ROOT"/>
    <child link="LARM1"/>
    <origin xyz="0 0.0995 0.145" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141593" upper="3.141593" effort="10" velocity="6"/>
    <rns:armature value="0.0187"/>
  </joint>
  <link name="LARM1">
    <inertial>
      <origin xyz="-5.69861e-05 -0.0110127 -0.0359362" rpy="0 0 0"/>
      <mass value="0.199031"/>
      <inertia ixx="0.000142087" ixy="-7.51502e-08" ixz="-5.75829e-08" iyy="0.000117938" iyz="3.3901e-05" izz="6.52462e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.02 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.015" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0 -0.02 -0.00875" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.0175"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 -0.02 -0.0175" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 -0.02 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 -0.01 -0.0175" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.005" length="0.02"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.0175" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.00875" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.0175"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
  </link>

  <joint name="LARM2" type="revolute">
    <parent link="LARM1"/>
    <child link="LARM2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.523599" upper="1.745329" effort="10" velocity="6"/>
    <rns:armature value="0.0187"/>
  </joint>
  <link name="LARM2">
    <inertial>
      <origin xyz="0.00991178 -0.00010261 -0.00228305" rpy="0 0 0"/>
      <mass value="0.201439"/>
      <inertia ixx="0.000135627" ixy="1.60475e-07" ixz="1.53617e-05" iyy="0.000153253" iyz="2.49619e-07" izz="7.07801e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0.01 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.005" length="0.02"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
  </link>

  <joint name="LARM3" type="revolute">
    <parent link="LARM2"/>
    <child link="LARM3"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.570796" upper="1.570796" effort="10" velocity="6"/>
    <rns:armature value="0.0187"/>
  </joint>
  <link name="LARM3">
    <inertial>
      <origin xyz="0.0683622 -0.00294852 -2.62502e-05" rpy="0 0 0"/>
      <mass value="0.218287"/>
      <inertia ixx="5.56209e-05" ixy="-8.96281e-07" ixz="-2.30691e-07" iyy="0.000107647" iyz="-2.35113e-07" izz="0.000120095"/>
    </inertial>
    <visual>
      <origin xyz="0.02 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.015" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0.02 0 -0.005" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.01"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.02 0 -0.01" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.0275 0 -0.01" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.005" length="0.015"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.035 0 -0.01" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.035 0 -0.005" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.01"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.035 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.068 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.012" length="0.066"/></geometry>
      <material name="body"/>
    </visual>
  </link>

  <joint name="LARM4" type="revolute">
    <parent link="LARM3"/>
    <child link="LARM4"/>
    <origin xyz="0.101 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.356194" upper="0" effort="10" velocity="6"/>
    <rns:armature value="0.0187"/>
  </joint>
  <link name="LARM4">
    <inertial>
      <origin xyz="0.0462509 -0.00506689 -0.00529948" rpy="0 0 0"/>
      <mass value="0.167592"/>
      <inertia ixx="3.4073e-05" ixy="-1.84659e-05" ixz="-2.39305e-06" iyy="0.000271298" iyz="1.29841e-06" izz="0.000281004"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.015" length="0.03"/></geometry>
      <material name="joint"/>
    </visual>
    <visual>
      <origin xyz="0 0.0075 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.005" length="0.015"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0 0.015 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.005 0.015 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.005" length="0.01"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.01 0.015 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.01 0.0075 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.005" length="0.015"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.01 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="body"/>
    </visual>
    <visual>
      <origin xyz="0.059875 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.012" length="0.09975"/></geometry>
      <material name="body"/>
    </visual>
  </link>

  <!-- left hand frame: 0.0876 m along the forearm (reference value; NOT the right one's 0.1122) -->
  <joint name="LARMEE" type="fixed">
    <parent link="LARM4"/>
    <child link="LARMEE"/>
    <origin xyz="0.0876 0 -0.0057" rpy="0 0 0"/>
  </joint>
  <link name="LARMEE">
    <!-- hand: sphere of radius 0.015 m whose front point is the frame origin (the contact point) -->
    <visual>
      <origin xyz="-0.015 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
      <material name="joint"/>
    </visual>
  </link>

</robot>
