#pragma once
// The exact models of the synthetic shapes, before densification (shapes.cpp).

#include "citylod/synth/model.h"

namespace citylod::synth::detail
{

PolygonModel make_plane_patch();
PolygonModel make_flat_box();
PolygonModel make_gable_house();
PolygonModel make_hip_house();
PolygonModel make_l_shape();
PolygonModel make_dormer_house();
PolygonModel make_tower();
PolygonModel make_dome();
PolygonModel make_block();
PolygonModel make_torus();
PolygonModel make_faceted_torus();

}  // namespace citylod::synth::detail
