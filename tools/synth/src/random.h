#pragma once
// The portable generator moved to the public header (gen seeds its own streams with it).
#include "citylod/synth/random.h"
