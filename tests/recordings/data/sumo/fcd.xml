<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-01-01T00:00:00 by Eclipse SUMO sumo 1.28.0
<sumoConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/sumoConfiguration.xsd">

    <input>
        <net-file value="net.net.xml"/>
        <route-files value="routes.rou.xml"/>
    </input>

    <output>
        <fcd-output value="fcd.xml"/>
    </output>

    <time>
        <step-length value="0.1"/>
    </time>

</sumoConfiguration>
-->

<!-- A hand-written test fixture in SUMO's FCD layout (every number made up; not SUMO output). -->

<fcd-export xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/fcd_file.xsd">
    <timestep time="0.00">
        <vehicle id="lorry" x="400.00" y="4.80" angle="270.00" type="lorry" speed="15.00" pos="200.00" lane="ba_0" slope="0.00"/>
        <vehicle id="ego" x="100.00" y="-4.80" angle="90.00" type="car" speed="20.00" pos="100.00" lane="ab_0" slope="0.00"/>
    </timestep>
    <timestep time="0.10">
        <vehicle id="lorry" x="398.50" y="4.80" angle="270.00" type="lorry" speed="15.00" pos="201.50" lane="ba_0" slope="0.00"/>
        <vehicle id="ego" x="102.00" y="-4.80" angle="90.00" type="car" speed="20.00" pos="102.00" lane="ab_0" slope="0.00"/>
        <vehicle id="merger" x="60.00" y="-4.80" angle="90.00" type="DEFAULT_VEHTYPE" speed="25.00" pos="60.00" lane="ab_0" slope="0.00" posLat="0.00" speedLat="0.00"/>
    </timestep>
    <timestep time="0.20">
        <vehicle id="lorry" x="397.00" y="4.80" angle="270.00" type="lorry" speed="15.00" pos="203.00" lane="ba_0" slope="0.00"/>
        <vehicle id="ego" x="104.00" y="-4.80" angle="90.00" type="car" speed="20.00" pos="104.00" lane="ab_0" slope="0.00"/>
        <vehicle id="merger" x="62.50" y="-4.40" angle="80.91" type="DEFAULT_VEHTYPE" speed="25.00" pos="62.50" lane="ab_0" slope="0.00" posLat="0.40" speedLat="4.00"/>
    </timestep>
    <timestep time="0.30">
        <vehicle id="lorry" x="395.50" y="4.80" angle="270.00" type="lorry" speed="15.00" pos="204.50" lane="ba_0" slope="0.00"/>
        <vehicle id="ego" x="106.00" y="-4.80" angle="90.00" type="car" speed="20.00" pos="106.00" lane="ab_0" slope="0.00"/>
        <vehicle id="merger" x="65.00" y="-4.00" angle="80.91" type="DEFAULT_VEHTYPE" speed="25.00" pos="65.00" lane="ab_0" slope="0.00" posLat="0.80" speedLat="4.00"/>
        <person id="walker" x="50.00" y="-8.00" angle="90.00" speed="1.20" pos="50.00" edge="ab" slope="0.00"/>
    </timestep>
    <timestep time="0.40">
        <vehicle id="lorry" x="394.00" y="4.80" angle="270.00" type="lorry" speed="15.00" pos="206.00" lane="ba_0" slope="0.00"/>
        <vehicle id="ego" x="108.00" y="-4.80" angle="90.00" type="car" speed="20.00" pos="108.00" lane="ab_0" slope="0.00"/>
        <vehicle id="merger" x="67.50" y="-3.60" angle="80.91" type="DEFAULT_VEHTYPE" speed="25.00" pos="67.50" lane="ab_0" slope="0.00" posLat="1.20" speedLat="4.00"/>
        <person id="walker" x="50.00" y="-8.00" angle="90.00" speed="1.20" pos="50.00" edge="ab" slope="0.00"/>
    </timestep>
    <timestep time="0.50">
        <vehicle id="lorry" x="392.50" y="4.80" angle="270.00" type="lorry" speed="15.00" pos="207.50" lane="ba_0" slope="0.00"/>
        <vehicle id="ego" x="110.00" y="-4.80" angle="90.00" type="car" speed="20.00" pos="110.00" lane="ab_0" slope="0.00"/>
        <vehicle id="merger" x="70.00" y="-3.20" angle="80.91" type="DEFAULT_VEHTYPE" speed="25.00" pos="70.00" lane="ab_0" slope="0.00" posLat="1.60" speedLat="4.00"/>
    </timestep>
    <timestep time="0.60">
        <vehicle id="lorry" x="391.00" y="4.80" angle="270.00" type="lorry" speed="15.00" pos="209.00" lane="ba_0" slope="0.00"/>
        <vehicle id="ego" x="112.00" y="-4.80" angle="90.00" type="car" speed="20.00" pos="112.00" lane="ab_0" slope="0.00"/>
        <vehicle id="merger" x="72.50" y="-2.80" angle="80.91" type="DEFAULT_VEHTYPE" speed="25.00" pos="72.50" lane="ab_1" slope="0.00" posLat="-1.20" speedLat="4.00"/>
    </timestep>
    <timestep time="0.70">
        <vehicle id="lorry" x="389.50" y="4.80" angle="270.00" type="lorry" speed="15.00" pos="210.50" lane="ba_0" slope="0.00"/>
        <vehicle id="ego" x="114.00" y="-4.80" angle="90.00" type="car" speed="20.00" pos="114.00" lane="ab_0" slope="0.00"/>
        <vehicle id="merger" x="75.00" y="-2.40" angle="80.91" type="DEFAULT_VEHTYPE" speed="25.00" pos="75.00" lane="ab_1" slope="0.00" posLat="-0.80" speedLat="4.00"/>
    </timestep>
    <timestep time="0.80">
        <vehicle id="lorry" x="388.00" y="4.80" angle="270.00" type="lorry" speed="15.00" pos="212.00" lane="ba_0" slope="0.00"/>
        <vehicle id="ego" x="116.00" y="-4.80" angle="90.00" type="car" speed="20.00" pos="116.00" lane="ab_0" slope="0.00"/>
        <vehicle id="merger" x="77.50" y="-2.00" angle="80.91" type="DEFAULT_VEHTYPE" speed="25.00" pos="77.50" lane="ab_1" slope="0.00" posLat="-0.40" speedLat="4.00"/>
    </timestep>
    <timestep time="0.90">
        <vehicle id="lorry" x="386.50" y="4.80" angle="270.00" type="lorry" speed="15.00" pos="213.50" lane="ba_0" slope="0.00"/>
        <vehicle id="ego" x="118.00" y="-4.80" angle="90.00" type="car" speed="20.00" pos="118.00" lane="ab_0" slope="0.00"/>
        <vehicle id="merger" x="80.00" y="-1.60" angle="80.91" type="DEFAULT_VEHTYPE" speed="25.00" pos="80.00" lane="ab_1" slope="0.00" posLat="0.00" speedLat="4.00"/>
    </timestep>
</fcd-export>
