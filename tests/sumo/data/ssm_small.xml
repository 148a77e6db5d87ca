<?xml version="1.0" encoding="UTF-8"?>

<!-- A hand-written test fixture in the layout of SUMO 1.28's SSM device output (every number made up; not
     SUMO output): a following pair seen by both vehicles, a crossing with a PET, a conflict without
     trajectories, and a globalMeasures element the reader skips. -->

<SSMLog>
    <conflict begin="1.00" end="1.40" ego="car1" foe="car0">
        <timeSpan values="1.00 1.10 1.20 1.30 1.40"/>
        <typeSpan values="2 2 2 2 18"/>
        <egoPosition values="10.00,-1.60 12.00,-1.60 14.00,-1.60 16.00,-1.60 18.00,-1.60"/>
        <egoLane values="road_0 road_0 road_0 road_0 road_0"/>
        <egoVelocity values="20.00,0.00 20.00,0.00 20.00,0.00 20.00,0.00 20.00,0.00"/>
        <foePosition values="25.00,-1.60 26.00,-1.60 27.00,-1.60 28.00,-1.60 29.00,-1.60"/>
        <foeVelocity values="10.00,0.00 10.00,0.00 10.00,0.00 10.00,0.00 10.00,0.00"/>
        <conflictPoint values="20.50,-1.60 21.50,-1.60 22.50,-1.60 23.50,-1.60 NA"/>
        <TTCSpan values="NA 1.65 1.40 1.30 NA"/>
        <minTTC time="1.30" position="23.50,-1.60" type="2" value="1.30" speed="20.00"/>
        <DRACSpan values="NA 3.03 3.57 3.85 NA"/>
        <maxDRAC time="1.30" position="23.50,-1.60" type="2" value="3.85" speed="20.00"/>
        <PET time="NA" position="NA" type="NA" value="NA" speed="NA"/>
        <PPETSpan values="NA NA NA NA NA"/>
    </conflict>
    <conflict begin="1.00" end="1.40" ego="car0" foe="car1">
        <timeSpan values="1.00 1.10 1.20 1.30 1.40"/>
        <typeSpan values="3 3 3 3 18"/>
        <egoPosition values="25.00,-1.60 26.00,-1.60 27.00,-1.60 28.00,-1.60 29.00,-1.60"/>
        <egoVelocity values="10.00,0.00 10.00,0.00 10.00,0.00 10.00,0.00 10.00,0.00"/>
        <foePosition values="10.00,-1.60 12.00,-1.60 14.00,-1.60 16.00,-1.60 18.00,-1.60"/>
        <foeVelocity values="20.00,0.00 20.00,0.00 20.00,0.00 20.00,0.00 20.00,0.00"/>
        <conflictPoint values="20.50,-1.60 21.50,-1.60 22.50,-1.60 23.50,-1.60 NA"/>
        <TTCSpan values="NA 1.65 1.40 1.30 NA"/>
        <minTTC time="1.30" position="23.50,-1.60" type="3" value="1.30" speed="10.00"/>
        <DRACSpan values="NA 3.03 3.57 3.85 NA"/>
        <maxDRAC time="1.30" position="23.50,-1.60" type="3" value="3.85" speed="10.00"/>
        <PET time="NA" position="NA" type="NA" value="NA" speed="NA"/>
    </conflict>
    <conflict begin="5.00" end="5.30" ego="bike" foe="car1">
        <timeSpan values="5.00 5.10 5.20 5.30"/>
        <typeSpan values="11 11 15 17"/>
        <egoPosition values="50.00,40.00,2.00 50.00,41.00,2.00 50.00,42.00,2.00 50.00,43.00,2.00"/>
        <egoVelocity values="0.00,10.00 0.00,10.00 0.00,10.00 0.00,10.00"/>
        <foePosition values="40.00,45.00 42.00,45.00 44.00,45.00 46.00,45.00"/>
        <foeVelocity values="20.00,0.00 20.00,0.00 20.00,0.00 20.00,0.00"/>
        <conflictPoint values="50.00,44.10 50.00,44.10 NA NA"/>
        <TTCSpan values="0.41 0.31 NA NA"/>
        <minTTC time="5.10" position="50.00,44.10" type="11" value="0.31" speed="10.00"/>
        <DRACSpan values="4.20 NA NA NA"/>
        <maxDRAC time="5.00" position="50.00,44.10" type="11" value="4.20" speed="10.00"/>
        <PET time="5.30" position="50.00,45.00" type="17" value="0.80" speed="10.00"/>
    </conflict>
    <conflict begin="7.00" end="9.00" ego="car1" foe="bike">
        <minTTC time="8.00" position="60.00,-1.60" type="2" value="1.10" speed="15.00"/>
        <maxDRAC time="NA" position="NA" type="NA" value="NA"/>
        <PET time="NA" position="NA" type="NA" value="NA" speed="NA"/>
    </conflict>
    <globalMeasures ego="car1">
        <timeSpan values="0.00 0.10"/>
        <SGAPSpan values="14.50 14.00"/>
        <minSGAP time="0.10" position="12.00,-1.60" value="14.00" leader="car0"/>
    </globalMeasures>
</SSMLog>
