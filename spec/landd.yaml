# landd: project-wide settings and the outputs every vehicle must provide.
# Edit, then `make gen` to regenerate gen/.
spec_version: 1
default_vehicle: mc

# What the detector reports. Bit positions are a wire contract (land-state frame),
# so entries are only ever appended.
outputs:
  states:            # one bit each in landd_output_t.states, in this order
    - ground_contact
    - maybe_landed
    - landed
    - freefall
    - in_ground_effect
    - disarm_request
  conditions:        # one bit each in landd_output_t.conditions (why it did or did not land)
    - low_thrust
    - no_vertical_movement
    - no_horizontal_movement
    - no_rotation
    - close_to_ground_or_skipped
    - in_descend
    - minimum_thrust
