<?xml version="1.0" encoding="UTF-8"?>
<Model name="arm" format="1">
  <Bodies>
    <Body name="ground" ground="true">
      <Marker name="base" location="0 0 0"/>
    </Body>
    <Body name="arm">
      <mass>1</mass>
      <mass_center>0.1 0 0</mass_center>
      <inertia>0.01 0.01 0.01 0 0 0</inertia>
      <Marker name="EM" location="0.3 0 -0.02"/>
      <Marker name="EL" location="0.3 0 0.02"/>
      <Outline markers="EM"/>
    </Body>
  </Bodies>
  <Joints>
    <Joint name="pin" parent="ground" child="arm" location_in_parent="0 0 0">
      <Rotation coordinate="q" axis="0 0 1"/>
    </Joint>
  </Joints>
  <Coordinates>
    <Coordinate name="q" default="0" min="-3" max="3"/>
  </Coordinates>
  <Muscles>
    <Muscle name="mus">
      <Origin body="ground" location="-0.2 -0.01 -0.03"/>
      <Cylinder body="ground" location="0 0 0" radius="0.05" wrap="left"/>
      <Insertion body="arm" location="0.2 0 0.03"/>
      <optimal_fiber_length min="0.06" max="0.24">0.12</optimal_fiber_length>
      <tendon_slack_length>0.25</tendon_slack_length>
      <max_isometric_force>1000</max_isometric_force>
    </Muscle>
  </Muscles>
  <Protocols>
    <Protocol name="lift" effort="proximal">
      <Apparatus body="arm" location="0.3 0 0"/>
      <HumeralAxis joint="pin" direction="1 0 0"/>
      <AxialRotation medial="EM" lateral="EL" reference="0 0 1"/>
      <Elevation from="base" to="EL" zero="1 0 0" toward="0 1 0"/>
      <Protraction from="base" to="EL" zero="1 0 0" toward="0 0 -1"/>
    </Protocol>
  </Protocols>
</Model>
