# No impairment: the emulator passes every sample through at once (the baseline of every study).
# Keys are described in common/linkemu/link_config.hpp; all are optional and default to "off".
state:      # plant → controller, dds::JointStateMsg
command:    # controller → plant, dds::TorqueCommandMsg
