/*
 * Tests of sim/load.c: reading a scene and its meshes from disk, paths
 * relative to the scene's directory, the arena retry, and the error text
 * ("FILE:LINE: message", "FILE: message", errno messages).
 * The scenes are written under a fresh mkdtemp directory in /tmp.
 */
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "harness.h"
#include "../sim/load.h"

static const char good_scene[] =
    "fixel 1\n"
    "size 40 30\n"
    "camera eye 0 0 3 target 0 0 0 up 0 1 0 fov 60 near 0.1 far 10\n"
    "light directional dir -1 -1 -1 diffuse 1 1 1 specular 1 1 1\n"
    "material m ambient 0.2 0.2 0.2 diffuse 0.8 0.2 0.2 specular 0.5 0.5 0.5 shininess 16\n"
    "mesh tri tri.obj\n"
    "mesh tri2 tri.obj\n"
    "mesh quad meshes/quad.obj\n"
    "object tri material m\n"
    "object quad material m translate 0 0 -1\n";

static const char tri_obj[] = "v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n";
static const char quad_obj[] = "# a quad, two triangles as a fan\n"
                               "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1 2 3 4\n";

typedef struct tmpdir {
    char root[32];
    char paths[16][PATH_MAX];   /* files and directories made, removed in reverse */
    int n;
} tmpdir_t;

static int tmp_make(tmpdir_t *t)
{
    memcpy(t->root, "/tmp/fixel-load-XXXXXX", sizeof "/tmp/fixel-load-XXXXXX");
    t->n = 0;
    return mkdtemp(t->root) ? 0 : -1;
}

static const char *tmp_path(tmpdir_t *t, const char *rel, char *buf, size_t n)
{
    snprintf(buf, n, "%s/%s", t->root, rel);
    return buf;
}

/* Remember root/rel for removal; returns its path. */
static const char *tmp_track(tmpdir_t *t, const char *rel)
{
    char buf[PATH_MAX];
    if (t->n >= 16)
        return NULL;
    tmp_path(t, rel, buf, sizeof buf);
    memcpy(t->paths[t->n], buf, sizeof buf);
    return t->paths[t->n++];
}

static int tmp_mkdir(tmpdir_t *t, const char *rel)
{
    const char *p = tmp_track(t, rel);
    return p ? mkdir(p, 0755) : -1;
}

static int tmp_write(tmpdir_t *t, const char *rel, const char *text)
{
    const char *p = tmp_track(t, rel);
    if (!p)
        return -1;
    FILE *f = fopen(p, "wb");
    if (!f)
        return -1;
    size_t len = strlen(text);
    int ok = fwrite(text, 1, len, f) == len;
    return fclose(f) == 0 && ok ? 0 : -1;
}

static int tmp_remove(tmpdir_t *t)
{
    int rc = 0;
    while (t->n > 0)
        rc |= remove(t->paths[--t->n]);
    return rc | rmdir(t->root);
}

static int starts_with(const char *s, const char *prefix)
{
    return strncmp(s, prefix, strlen(prefix)) == 0;
}

static int mem_is_zero(const sim_scene_mem_t *m)
{
    return !m->arena && !m->texts && m->ntexts == 0 && m->arena_size == 0;
}

FX_TEST(load_missing_file)
{
    tmpdir_t t;
    CHECK_EQ(tmp_make(&t), 0);
    char path[PATH_MAX], want[PATH_MAX + 64], err[512];
    tmp_path(&t, "missing.scene", path, sizeof path);
    fx_scene_t scene;
    sim_scene_mem_t mem;
    CHECK_EQ(sim_load_scene(path, &scene, &mem, err, sizeof err), -ENOENT);
    snprintf(want, sizeof want, "%s: %s", path, strerror(ENOENT));
    CHECK_STR(err, want);
    CHECK(mem_is_zero(&mem));
    sim_scene_free(&mem); /* safe after a failure */

    /* a directory is not a scene file */
    CHECK(sim_load_scene(t.root, &scene, &mem, err, sizeof err) < 0);
    snprintf(want, sizeof want, "%s: ", t.root);
    CHECK_MSG(starts_with(err, want), "%s", err);
    CHECK(mem_is_zero(&mem));

    /* a short error buffer is still terminated */
    char small[8];
    CHECK(sim_load_scene(path, &scene, &mem, small, sizeof small) < 0);
    CHECK_EQ(strlen(small), sizeof small - 1);
    CHECK_EQ(tmp_remove(&t), 0);
}

FX_TEST(load_mesh_relative_to_scene_dir)
{
    tmpdir_t t;
    CHECK_EQ(tmp_make(&t), 0);
    CHECK_EQ(tmp_mkdir(&t, "sub"), 0);
    CHECK_EQ(tmp_mkdir(&t, "sub/meshes"), 0);
    CHECK_EQ(tmp_write(&t, "sub/a.scene", good_scene), 0);
    CHECK_EQ(tmp_write(&t, "sub/tri.obj", tri_obj), 0);
    CHECK_EQ(tmp_write(&t, "sub/meshes/quad.obj", quad_obj), 0);

    char path[PATH_MAX], err[512] = "";
    fx_scene_t scene;
    sim_scene_mem_t mem;
    /* absolute scene path: meshes beside it, whatever the current directory */
    tmp_path(&t, "sub/a.scene", path, sizeof path);
    int rc = sim_load_scene(path, &scene, &mem, err, sizeof err);
    CHECK_MSG(rc == 0, "rc %d: %s", rc, err);
    if (rc == 0) {
        CHECK_EQ(scene.width, 40);
        CHECK_EQ(scene.height, 30);
        CHECK_EQ(scene.nmeshes, 3);
        if (scene.nmeshes == 3) {
            CHECK_EQ(scene.meshes[0].ntris, 1);
            CHECK_EQ(scene.meshes[2].ntris, 2);
            CHECK_EQ(scene.meshes[2].nverts, 4);
        }
        /* the scene and two mesh files: tri.obj was read once for two meshes */
        CHECK_EQ(mem.ntexts, 3);
        CHECK(mem.arena && mem.arena_used <= mem.arena_size);
        sim_scene_free(&mem);
        CHECK(mem_is_zero(&mem));
    }

    /* relative scene path from the parent directory: "sub/tri.obj" */
    char cwd[PATH_MAX];
    CHECK(getcwd(cwd, sizeof cwd) != NULL);
    CHECK_EQ(chdir(t.root), 0);
    rc = sim_load_scene("sub/a.scene", &scene, &mem, err, sizeof err);
    CHECK_MSG(rc == 0, "rc %d: %s", rc, err);
    if (rc == 0) {
        CHECK_EQ(mem.ntexts, 3);
        if (mem.ntexts == 3) {
            CHECK_STR(mem.texts[1].path, "sub/tri.obj");
            CHECK_STR(mem.texts[2].path, "sub/meshes/quad.obj");
        }
    }
    sim_scene_free(&mem);
    /* and from the scene's own directory: "tri.obj" as written */
    CHECK_EQ(chdir("sub"), 0);
    rc = sim_load_scene("a.scene", &scene, &mem, err, sizeof err);
    CHECK_MSG(rc == 0, "rc %d: %s", rc, err);
    if (rc == 0 && mem.ntexts == 3)
        CHECK_STR(mem.texts[1].path, "tri.obj");
    sim_scene_free(&mem);
    CHECK_EQ(chdir(cwd), 0);
    CHECK_EQ(tmp_remove(&t), 0);
}

FX_TEST(load_missing_mesh)
{
    tmpdir_t t;
    CHECK_EQ(tmp_make(&t), 0);
    CHECK_EQ(tmp_mkdir(&t, "sub"), 0);
    CHECK_EQ(tmp_write(&t, "sub/a.scene", good_scene), 0);
    /* tri.obj present, meshes/quad.obj missing */
    CHECK_EQ(tmp_write(&t, "sub/tri.obj", tri_obj), 0);
    char cwd[PATH_MAX], err[512] = "";
    CHECK(getcwd(cwd, sizeof cwd) != NULL);
    CHECK_EQ(chdir(t.root), 0);
    fx_scene_t scene;
    sim_scene_mem_t mem;
    int rc = sim_load_scene("sub/a.scene", &scene, &mem, err, sizeof err);
    CHECK_EQ(rc, -ENOENT);
    /* the loader reports "sub/meshes/quad.obj: No such file or directory";
     * the parser may add where the mesh was named */
    CHECK_MSG(strstr(err, "sub/meshes/quad.obj") != NULL, "%s", err);
    CHECK_MSG(strstr(err, strerror(ENOENT)) != NULL, "%s", err);
    CHECK(mem_is_zero(&mem));
    sim_scene_free(&mem);
    CHECK_EQ(chdir(cwd), 0);
    CHECK_EQ(tmp_remove(&t), 0);
}

FX_TEST(load_parse_error_file_line)
{
    tmpdir_t t;
    CHECK_EQ(tmp_make(&t), 0);
    CHECK_EQ(tmp_write(&t, "bad.scene", "fixel 1\nsize 40 30\nbogus 1 2 3\n"), 0);
    CHECK_EQ(tmp_write(&t, "badobj.scene",
                       "fixel 1\n"
                       "size 40 30\n"
                       "camera eye 0 0 3 target 0 0 0 up 0 1 0 fov 60 near 0.1 far 10\n"
                       "material m ambient 0.2 0.2 0.2 diffuse 0.8 0.2 0.2 specular 0 0 0 "
                       "shininess 16\n"
                       "mesh broken broken.obj\n"
                       "object broken material m\n"),
             0);
    /* line 4: a face with a vertex index that does not exist */
    CHECK_EQ(tmp_write(&t, "broken.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"), 0);
    char path[PATH_MAX], want[PATH_MAX + 8], err[512] = "";
    fx_scene_t scene;
    sim_scene_mem_t mem;

    tmp_path(&t, "bad.scene", path, sizeof path);
    CHECK_EQ(sim_load_scene(path, &scene, &mem, err, sizeof err), -EINVAL);
    snprintf(want, sizeof want, "%s:3: ", path);
    CHECK_MSG(starts_with(err, want) && strlen(err) > strlen(want), "\"%s\"", err);
    CHECK(mem_is_zero(&mem));
    sim_scene_free(&mem); /* in case it loaded after all */

    tmp_path(&t, "badobj.scene", path, sizeof path);
    CHECK_EQ(sim_load_scene(path, &scene, &mem, err, sizeof err), -EINVAL);
    CHECK_MSG(strstr(err, "broken.obj:4: ") != NULL, "\"%s\"", err);
    CHECK(mem_is_zero(&mem));
    sim_scene_free(&mem);
    CHECK_EQ(tmp_remove(&t), 0);
}

FX_TEST(load_arena_retry)
{
    tmpdir_t t;
    CHECK_EQ(tmp_make(&t), 0);
    CHECK_EQ(tmp_mkdir(&t, "meshes"), 0);
    CHECK_EQ(tmp_write(&t, "a.scene", good_scene), 0);
    CHECK_EQ(tmp_write(&t, "tri.obj", tri_obj), 0);
    CHECK_EQ(tmp_write(&t, "meshes/quad.obj", quad_obj), 0);
    char path[PATH_MAX], err[512] = "";
    tmp_path(&t, "a.scene", path, sizeof path);
    fx_scene_t scene;
    sim_scene_mem_t mem;

    /* default rule: 8 x the text + 64 KB is plenty here, no retry */
    int rc = sim_load_scene(path, &scene, &mem, err, sizeof err);
    CHECK_MSG(rc == 0, "rc %d: %s", rc, err);
    CHECK_EQ(mem.arena_size, 8 * (sizeof good_scene - 1) + 65536);
    size_t used = mem.arena_used;
    int nmeshes = scene.nmeshes;
    sim_scene_free(&mem);

    /* a 64-byte first arena cannot hold the scene: -ENOMEM, retried larger */
    rc = sim_load_scene_ex(path, &scene, &mem, 64, err, sizeof err);
    CHECK_MSG(rc == 0, "rc %d: %s", rc, err);
    if (rc == 0) {
        CHECK(mem.arena_size > 64);
        CHECK(mem.arena_used <= mem.arena_size);
        CHECK_EQ(mem.arena_used, used);
        CHECK_EQ(scene.nmeshes, nmeshes);
        CHECK_EQ(mem.ntexts, 3); /* each file read once despite the retries */
    }
    sim_scene_free(&mem);
    sim_scene_free(&mem); /* twice is harmless */
    CHECK(mem_is_zero(&mem));
    CHECK_EQ(tmp_remove(&t), 0);
}
