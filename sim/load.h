/*
 * Host helper: load a scene file from disk with the core's integer parser
 * (fixel/parse.h).
 *
 * The scene file is read whole; `mesh NAME FILE.obj` paths are resolved
 * relative to the scene file's directory (absolute paths are used as they
 * are) and read on demand, each file once. Parsing starts with an arena of
 * 8 x (all text read so far) + 64 KB and is retried with at least twice the
 * arena while the parser reports -ENOMEM, up to SIM_ARENA_MAX bytes.
 *
 * Errors are formatted for people: "FILE:LINE: message", or "FILE: message"
 * when the error is not about a line, e.g.
 *   scenes/demo.scene:12: unknown statement 'colour'
 *   scenes/demo.scene:9: mesh 'x': scenes/x.obj: No such file or directory
 *   scenes/meshes/bad.obj:4: vertex index 3 out of range (2 in the file)
 * A mesh file is named as it was opened (the parser knows only the path as
 * written in the scene, "meshes/bad.obj"; the loader puts the directory in).
 */
#ifndef FIXEL_SIM_LOAD_H
#define FIXEL_SIM_LOAD_H

#include <stddef.h>
#include "fixel/parse.h"
#include "fixel/scene.h"

#define SIM_ARENA_MAX ((size_t)1 << 30)   /* give up beyond 1 GB of arena */

/* A file read for the scene: the scene file itself or one mesh. */
typedef struct sim_text {
    char *path;         /* as opened: the scene's directory + the path in the scene */
    char *name;         /* the path as written in the scene; NULL for the scene file */
    char *text;         /* NUL-terminated; len excludes the NUL */
    size_t len;
} sim_text_t;

/* Everything a loaded scene owns: the arena its materials, meshes and
 * objects live in, and the file texts. The parser needs the texts only
 * while it runs, but they are kept until sim_scene_free so that nothing
 * parsed can point at freed text. Zero-initialise before the first use
 * (or let sim_load_scene do it); sim_scene_free is safe on a zeroed or
 * already freed struct. */
typedef struct sim_scene_mem {
    void *arena;
    size_t arena_size;      /* bytes allocated */
    size_t arena_used;      /* bytes the parse used */
    sim_text_t *texts;
    size_t ntexts, texts_cap;
    size_t text_bytes;      /* sum of all text lengths */
} sim_scene_mem_t;

/* Load `path` into *scene. Returns 0, or a negative errno code (-ENOENT,
 * -EINVAL for a parse error, -ENOMEM, ...) with the message in errbuf
 * (always NUL-terminated when errlen > 0). On failure nothing stays
 * allocated (mem is left zeroed). */
int sim_load_scene(const char *path, fx_scene_t *scene, sim_scene_mem_t *mem, char *errbuf,
                   size_t errlen);

/* The same with a chosen first arena size (0 = the default rule); lets the
 * tests exercise the -ENOMEM retry. */
int sim_load_scene_ex(const char *path, fx_scene_t *scene, sim_scene_mem_t *mem,
                      size_t first_arena, char *errbuf, size_t errlen);

void sim_scene_free(sim_scene_mem_t *mem);

#endif /* FIXEL_SIM_LOAD_H */
