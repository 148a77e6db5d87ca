<?xml version="1.0" encoding="UTF-8"?>

<!-- A hand-written test fixture: the vTypes of fcd.xml beside it (the merger has none: DEFAULT_VEHTYPE). -->

<routes>
    <vType id="car" length="4.50" width="1.80" minGap="2.50" vClass="passenger"/>
    <vTypeDistribution id="heavy">
        <vType id="lorry" length="12.00" minGap="3.00" vClass="truck" probability="1.0"/>
    </vTypeDistribution>
    <route id="east" edges="ab"/>
    <route id="west" edges="ba"/>
    <vehicle id="lorry" type="heavy" route="west" depart="0.00" departPos="200" departSpeed="15"/>
    <vehicle id="ego" type="car" route="east" depart="0.00" departPos="100" departSpeed="20"/>
    <vehicle id="merger" route="east" depart="0.10" departPos="60" departSpeed="25"/>
</routes>
