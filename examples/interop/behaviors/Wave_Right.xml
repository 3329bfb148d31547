<?xml version="1.0" encoding="utf-8"?>
<!-- Our own example: an FC Portugal style slot behaviour (angles in their sign convention). -->
<behavior description="wave the right arm" auto_head="1">
  <slot delta="0.2">
    <move id="15" angle="-120"/>   <!-- raj1: arm up -->
    <move id="17" angle="20"/>     <!-- raj2: FCP +20 is ours -20 (away from the body) -->
    <move id="21" angle="30"/>     <!-- raj4 -->
  </slot>
  <slot delta="0.12">
    <move id="19" angle="-40"/>    <!-- raj3 -->
  </slot>
  <slot delta="0.12">
    <move id="19" angle="40"/>
  </slot>
  <slot delta="0.3"/>
</behavior>
