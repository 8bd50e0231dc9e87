# SPDX-License-Identifier: MIT
# The detector: joins the colour and geometry stages (part of cuboid_core).
target_sources(cuboid_core PRIVATE detector_base.cpp detector.cpp ablations.cpp)
