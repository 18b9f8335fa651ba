// ground.h is header-only for speed; this unit keeps the sim library non-empty and checks the header
// compiles on its own.
#include "sim/world/ground.h"
