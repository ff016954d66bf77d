// Compiled as a source of layer LAYER, it includes HEADER of a layer above: the build must fail
// with "No such file" (the layer's include path does not reach up). See tests/CMakeLists.txt.
#include LAYERING_HEADER

int layeringProbe() { return 0; }
