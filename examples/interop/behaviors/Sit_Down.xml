<?xml version="1.0" encoding="utf-8"?>
<!-- Our own example: a slot behaviour written as FC Portugal ships theirs, in their sign
     convention and with some targets beyond the joint limits (the league's server clamps them;
     `skilldsl import` clamps them too, with warning X255). -->
<behavior description="sit down and stand up again" auto_head="1">
  <slot delta="0.4">
    <move id="2" angle="0"/>   <move id="3" angle="0"/>    <!-- hip yaw-pitch -->
    <move id="6" angle="60"/>  <move id="7" angle="60"/>   <!-- hip pitch -->
    <move id="8" angle="-110"/> <move id="9" angle="-110"/> <!-- knees bend negative -->
    <move id="10" angle="55"/> <move id="11" angle="55"/>  <!-- ankle pitch -->
    <move id="14" angle="-20"/> <move id="15" angle="-20"/> <!-- arms forward for balance -->
    <move id="20" angle="40"/> <move id="21" angle="40"/>  <!-- elbows bend positive -->
  </slot>
  <slot delta="0.3">
    <move id="6" angle="110"/> <move id="7" angle="110"/>  <!-- beyond the limit (100): clamped -->
    <move id="8" angle="-135"/> <move id="9" angle="-135"/> <!-- beyond -130: clamped -->
  </slot>
  <slot delta="0.6">
    <move id="6" angle="18"/>  <move id="7" angle="18"/>
    <move id="8" angle="10"/>  <move id="9" angle="-30"/>  <!-- +10: a straight knee, clamped to 1 -->
    <move id="10" angle="18"/> <move id="11" angle="18"/>
    <move id="14" angle="-90"/> <move id="15" angle="-90"/>
    <move id="20" angle="50"/> <move id="21" angle="50"/>
  </slot>
</behavior>
