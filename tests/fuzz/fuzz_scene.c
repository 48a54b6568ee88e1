/* libFuzzer harness: the scene parser (fx_scene_parse) on any text; a parse
 * that succeeds must give a scene fx_scene_validate accepts. */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fx_scene_t scene;
    fuzz_input_t in;
    if (fuzz_parse(data, size, &scene, &in) == 0 && fx_scene_validate(&scene) != 0)
        abort();
    return 0;
}
