<?xml version="1.0" encoding="UTF-8"?>
<!-- The smallest useful model: one arm on a pin joint about z, one muscle wrapping a cylinder.
     Geometry mirrors OpenSim 4.6's wrap test model (wrap_cylinder.osim of its test models:
     ground + `arm` on a PinJoint, origin (-0.2 -0.01 -0.03) on ground, insertion (0.2 0 0.03) on
     the arm, r = 0.05 cylinder on ground along z; wrap="left" is its quadrant +y), so its paths
     can be checked against OpenSim. -->
<Model name="arm_cylinder" format="1">
  <credits>Example fixture for model-tool; geometry after OpenSim 4.6's wrap test model.</credits>
  <Bodies>
    <Body name="ground" ground="true">
      <Marker name="base" location="0 0 0"/>
    </Body>
    <Body name="arm">
      <mass>1</mass>
      <mass_center>0.1 0 0</mass_center>
      <inertia>0.01 0.01 0.01 0 0 0</inertia>
      <Marker name="tip" location="0.3 0 0"/>
    </Body>
  </Bodies>
  <Joints>
    <Joint name="pin" parent="ground" child="arm" location_in_parent="0 0 0">
      <Rotation coordinate="q" axis="0 0 1"/>
    </Joint>
  </Joints>
  <Coordinates>
    <Coordinate name="q" default="0" min="-3.14159" max="3.14159"/>
  </Coordinates>
  <Muscles max_stress="330000" curves="thelen2003">
    <Muscle name="mus">
      <Origin body="ground" location="-0.2 -0.01 -0.03"/>
      <Cylinder body="ground" location="0 0 0" radius="0.05" length="0.3" wrap="left"/>
      <Insertion body="arm" location="0.2 0 0.03"/>
      <optimal_fiber_length min="0.06" max="0.24">0.12</optimal_fiber_length>
      <tendon_slack_length min="0.125" max="0.5">0.25</tendon_slack_length>
      <max_isometric_force>1000</max_isometric_force>
      <pennation_angle>0</pennation_angle>
    </Muscle>
  </Muscles>
</Model>
