<?xml version="1.0" encoding="UTF-8"?>
<!-- Test fixture: every element of the format once. Numbers are shoulder-like (DAS3 scale) but
     this is not the default model. Comments and uneven indentation are deliberate: the
     format-preserving patch must keep them. -->
<Model name="girdle_fixture" format="1">
  <credits>Fixture for model-tool's tests.</credits>
  <gravity>0 -9.80665 0</gravity>
  <Bodies>
    <Body name="thorax" ground="true">
      <Marker name="IJ" location="0 0 0"/>
    </Body>
    <Body name="clavicle">
      <mass>0.156</mass>
      <mass_center>0.0983 0.0167 0.0042</mass_center>
      <!-- products with the sign that makes this a physical tensor -->
      <inertia>6.4e-6 2.63e-5 2.43e-5 6.7e-6 9.5e-6 -2.9e-6</inertia>
      <Marker name="SC" location="0 0 0"/>
    </Body>
    <Body name="scapula">
      <mass>0.70396</mass>
      <mass_center>-0.0554 -0.0353 -0.0489</mass_center>
      <inertia>0.001 0.001 0.001 0 0 0</inertia>
      <Marker name="AC" location="0 0 0"/>
      <Marker name="TS" location="-0.1274 -0.0228 -0.0346"/>
    </Body>
      <Body name="humerus">
         <mass>2.0325</mass>
         <mass_center>0 -0.164502 0</mass_center>
         <inertia>0.0132 0.001988 0.0132 0 0 0</inertia>
         <PointMass name="forearm_hand" location="0 -0.2904 0" mass="1.6178"/>
         <Marker name="EM" location="-0.0073 -0.2904 -0.0326"/>
         <Marker name="EL" location="0.0068 -0.2817 0.0364"/>
         <Marker name="elbow" location="0 -0.2904 0"/>
      </Body>
  </Bodies>
  <Joints>
    <Joint name="sternoclavicular" parent="thorax" child="clavicle" location_in_parent="0.0014 -0.0152 0.0028">
      <Rotation coordinate="sc_protraction" axis="0 1 0"/>
      <Rotation coordinate="sc_elevation" axis="0 0 1"/>
      <Rotation coordinate="sc_axial" axis="1 0 0"/>
    </Joint>
    <Joint name="acromioclavicular" parent="clavicle" child="scapula" location_in_parent="0.2 0.02 0.05"
           orientation_in_parent="0 0 0">
      <Rotation coordinate="ac_protraction" axis="0 1 0"/>
      <Rotation coordinate="ac_tilt" axis="0 0 1"/>
      <Rotation coordinate="ac_winging" axis="1 0 0"/>
    </Joint>
    <Joint name="glenohumeral" parent="scapula" child="humerus" location_in_parent="-0.01 -0.035 0.01">
      <Rotation coordinate="gh_plane" axis="0 1 0"/>
      <Rotation coordinate="gh_elevation" axis="0 0 1"/>
      <Rotation coordinate="gh_axial" axis="0 1 0"/>
    </Joint>
  </Joints>
  <Coordinates>
    <Coordinate name="sc_protraction" default="-0.3708" min="-0.8" max="0.2"/>
    <Coordinate name="sc_elevation" default="0.1318" min="-0.2" max="0.6"/>
    <Coordinate name="sc_axial" default="0.2227" min="-0.5" max="0.8" locked="false"/>
    <Coordinate name="ac_protraction" default="0.6206" min="0" max="1.2"/>
    <Coordinate name="ac_tilt" default="-0.4353" min="-1" max="0.3"/>
    <Coordinate name="ac_winging" default="-0.3132" min="-1" max="0.5"/>
    <Coordinate name="gh_plane" default="0.4342" min="-1.6" max="1.6"/>
    <Coordinate name="gh_elevation" default="0.4983" min="0" max="2.2"/>
    <Coordinate name="gh_axial" default="0.273" min="-1.6" max="1.6"/>
  </Coordinates>
  <Constraints>
    <EllipsoidContact name="scapulothoracic" body="thorax" center="0 -0.1486 0.0591"
                      radii="0.147 0.2079 0.0944" dependent="ac_tilt ac_winging">
      <Point name="TS" body="scapula" location="-0.1274 -0.0228 -0.0346"/>
      <Point name="AI" body="scapula" location="-0.1257 -0.1223 -0.0275"/>
    </EllipsoidContact>
  </Constraints>
  <Muscles max_stress="330000" curves="thesis" tendon_strain_at_fom="0.0335" tendon="compliant">
    <Muscle name="trapc">
      <Origin body="thorax" location="-0.02 0.09 0.06"/>
      <Cylinder body="thorax" location="0 0.02 0.03" orientation="0 1.5708 0" radius="0.04" length="0.2" wrap="right"/>
      <Insertion body="clavicle" location="0.11 0.01 0"/>
      <optimal_fiber_length min="0.05" max="0.4">0.1862</optimal_fiber_length>
        <tendon_slack_length   min="0.0001" max="0.2" >0.0048</tendon_slack_length>
      <volume>1.1623e-4</volume>   <!-- Fom = max_stress * volume / Lom -->
      <pennation_angle>0</pennation_angle>
    </Muscle>
    <Muscle name="serant" curves="thelen2003" max_stress="300000" tendon_strain_at_fom="0.04">
      <Origin body="thorax" location="0.09 -0.14 -0.05"/>
      <ViaPoint body="thorax" location="0.11 -0.12 0.02"/>
      <Sphere body="thorax" location="0 -0.1486 0.0591" radius="0.09" wrap="left"/>
      <Insertion body="scapula" location="-0.11 -0.09 -0.03"/>
      <optimal_fiber_length>0.15</optimal_fiber_length>
      <tendon_slack_length>0.01</tendon_slack_length>
      <max_isometric_force>300</max_isometric_force>
    </Muscle>
    <Muscle name="ltd" tendon="rigid">
      <Origin body="thorax" location="-0.05 -0.25 0.1"/>
      <DoubleCylinder>
        <UCylinder body="thorax" location="0.1 -0.2 0.05" radius="0.08" wrap="right"/>
        <VCylinder body="humerus" location="0 -0.05 0" orientation="1.5708 0 0" radius="0.015" wrap="left"/>
      </DoubleCylinder>
      <Insertion body="humerus" location="0.005 -0.06 -0.005"/>
      <optimal_fiber_length>0.25</optimal_fiber_length>
      <tendon_slack_length>0.08</tendon_slack_length>
      <volume>1.8e-4</volume>
      <pennation_angle>0.1</pennation_angle>
    </Muscle>
    <Muscle name="pmjc">
      <Origin body="clavicle" location="0.05 0 0.01"/>
      <Stub body="humerus" location="0 0 0" radius="0.025" length="0.1" wrap="left"/>
      <Insertion body="humerus" location="0.01 -0.07 0.01"/>
      <optimal_fiber_length>0.14</optimal_fiber_length>
      <tendon_slack_length>0.005</tendon_slack_length>
      <volume>5e-5</volume>
    </Muscle>
  </Muscles>
  <Protocols>
    <Protocol name="elevation" effort="proximal">
      <Apparatus body="humerus" location="0 -0.2904 0"/>
      <HumeralAxis joint="glenohumeral" direction="0 -1 0"/>
      <AxialRotation medial="EM" lateral="EL" reference="1 0 0"/>
      <Fixed coordinate="sc_axial"/>
      <Elevation from="IJ" to="AC" zero="1 0 0" toward="0 1 0" reference="default"/>
      <Protraction from="IJ" to="AC" zero="1 0 0" toward="0 0 -1"/>
    </Protocol>
    <Protocol name="protraction" effort="distal">
      <Apparatus body="humerus" location="0 -0.2904 0"/>
      <HumeralAxis joint="glenohumeral" direction="0 0 -1"/>
      <AxialRotation medial="EM" lateral="EL" reference="1 0 0" internal_rotation="1.047"/>
      <Fixed coordinate="sc_axial" value="0.2227"/>
      <Elevation from="IJ" to="AC" zero="1 0 0" toward="0 1 0"/>
      <Protraction from="IJ" to="AC" zero="1 0 0" toward="0 0 -1" reference="absolute"/>
    </Protocol>
  </Protocols>
</Model>
