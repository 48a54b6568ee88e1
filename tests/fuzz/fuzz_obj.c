/* libFuzzer harness: the OBJ parser (fx_obj_parse) on any text; a mesh it
 * accepts has valid indices and unit normals (checked as a scene would),
 * and carries fx_mesh_check's mark with its box. */
#include <errno.h>

#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static unsigned char mem[FUZZ_ARENA];
    fx_arena_t arena;
    fx_parse_error_t err;
    fx_mesh_t mesh;
    int rc;

    fx_arena_init(&arena, mem, sizeof mem);
    rc = fx_obj_parse(&mesh, (const char *)data, size, "fuzz.obj", &arena, &err);
    if (rc != 0) {
        if (err.message[0] == '\0' || strncmp(err.message, "internal", 8) == 0 ||
            (rc != -EINVAL && rc != -ENOMEM))
            abort();
        return 0;
    }
    if (mesh.nverts < 1 || mesh.nverts > 65535 || mesh.ntris < 1)
        abort();
    for (uint32_t i = 0; i < 3 * mesh.ntris; i++)
        if (mesh.tris[i] >= mesh.nverts)
            abort();
    for (uint32_t i = 0; i < mesh.nverts; i++) {
        int64_t x = mesh.normal[i].x, y = mesh.normal[i].y, z = mesh.normal[i].z;
        int64_t l2 = x * x + y * y + z * z;   /* unit: 2^32 within 1/64 */
        if (l2 < ((int64_t)1 << 32) - ((int64_t)1 << 26) || l2 > ((int64_t)1 << 32) + ((int64_t)1 << 26))
            abort();
    }
    if (mesh.checked != 1)
        abort();
    for (uint32_t i = 0; i < mesh.nverts; i++) {
        const fx_vec3_t p = mesh.pos[i];
        if (p.x < mesh.box_lo.x || p.y < mesh.box_lo.y || p.z < mesh.box_lo.z || p.x > mesh.box_hi.x ||
            p.y > mesh.box_hi.y || p.z > mesh.box_hi.z)
            abort();
    }
    return 0;
}
