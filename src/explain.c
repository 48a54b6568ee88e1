/*
 * fixel plan explanation (see fixel/explain.h). The decisions are three
 * tables of one row each: a name, the condition under which the stage runs
 * (an expression of the plan p, the scene s and the light or object index
 * i), and the reason printed when it runs and when it is skipped. Adding a
 * plan decision is adding a row.
 */
#include <errno.h>

#include "fixel/explain.h"

typedef struct ex {
    const fx_plan_t *p;
    const fx_scene_t *s;
    fx_explain_fn emit;
    void *ctx;
    int lines;
} ex_t;

static const char *const light_type_name[] = {"directional", "point", "spot"};
static const char *const shading_name[] = {"flat", "gouraud", "phong"};

static int rgb_zero(fx_rgb_t c) { return !(c.r | c.g | c.b); }

/* Some object drawn with a material whose specular is not zero. */
static int any_specular_material(const fx_scene_t *s)
{
    for (int i = 0; i < s->nobjects; i++)
        if (!rgb_zero(s->materials[s->objects[i].material].specular))
            return 1;
    return 0;
}

/* The object is only moved: its model matrix's 3x3 is the identity. */
static int moved_only(const fx_object_t *o)
{
    fx_mat4_t m;
    fx_mat4_object(&m, o->scale, o->rotate_deg, o->translate);
    return fx_mat4_is_translation(&m);
}

static int casters(const fx_scene_t *s)
{
    int n = 0;
    for (int i = 0; i < s->nobjects; i++)
        n += s->objects[i].cast != 0;
    return n;
}

static int shadow_lights(const fx_scene_t *s)
{
    int n = 0;
    for (int i = 0; i < s->nlights; i++)
        n += s->lights[i].shadow != 0;
    return n;
}

static const char *no_shadow_pass_why(const fx_scene_t *s)
{
    if (s->shadow_mode == FX_SHADOWS_NONE)
        return "shadows none";
    if (s->shadow_mode == FX_SHADOWS_PLANE)
        return "ground-plane shadows need no buffer";
    if (!shadow_lights(s))
        return "no light flagged shadow";
    return "no object casts";
}

#define LIGHT(i) (&p->shade.lights[i])
#define OBJ(i) (&s->objects[i])
#define MAT(i) (&s->materials[OBJ(i)->material])

typedef struct rule {
    const char *name;
    int (*runs)(const fx_plan_t *p, const fx_scene_t *s, int i);
    const char *why_run, *why_skip;
} rule_t;

/* ---- the decisions: one row each --------------------------------------
 * X(function, name, runs when, why it runs, why it is skipped) */
#define FRAME_RULES(X)                                                                            \
    X(f_shadow, "shadow pass", p->nshadow > 0, "shadow lights with casters", NULL)                 \
    X(f_flat, "flat path", p->uses[FX_SHADE_FLAT], "some object is drawn flat", "no object is drawn flat") \
    X(f_gouraud, "gouraud path", p->uses[FX_SHADE_GOURAUD], "some object is drawn gouraud",        \
      "no object is drawn gouraud")                                                               \
    X(f_phong, "phong path", p->uses[FX_SHADE_PHONG], "some object is drawn phong", "no object is drawn phong") \
    X(f_override, "shading override", p->shading_override >= 0, "every object drawn the same way", \
      "each object's own shading")

#define LIGHT_RULES(X)                                                                            \
    X(l_active, "lighting", LIGHT(i)->active, "", "zero direction: lights nothing")                \
    X(l_atten, "attenuation", LIGHT(i)->type != FX_LIGHT_DIRECTIONAL && LIGHT(i)->attenuate,       \
      "kc kl kq not 1 0 0", "directional, or kc kl kq = 1 0 0")                                   \
    X(l_spot, "spot factor", LIGHT(i)->type == FX_LIGHT_SPOT, "spot light", "not a spot light")    \
    X(l_spec, "specular", FX_ENABLE_SPECULAR && !rgb_zero(s->lights[i].specular) &&                \
      any_specular_material(s), "light and some material have specular",                         \
      "light's or every material's specular is 0, or FX_ENABLE_SPECULAR=0")                        \
    X(l_shadow, "shadow map", (p->shadow_split >> i) & 1u, "flagged shadow, buffer mode, casters", \
      "no shadow map for this light")

#define OBJECT_RULES(X)                                                                           \
    X(o_cull, "back faces", !OBJ(i)->cull_back, "drawn: cull none", "culled: cull back")           \
    X(o_model, "model products", !moved_only(OBJ(i)), "rotated or scaled: 9 products a vertex",     \
      "only moved: vertices translated, normals as they are")                                     \
    X(o_spec, "specular", FX_ENABLE_SPECULAR && !rgb_zero(MAT(i)->specular), "material specular not 0", \
      "material specular is 0, or FX_ENABLE_SPECULAR=0")                                           \
    X(o_cast, "casts", p->nshadow > 0 && OBJ(i)->cast, "drawn into the shadow maps",               \
      "not drawn into any shadow map")                                                            \
    X(o_convex, "depth-test skip", OBJ(i)->cull_back && s->meshes[OBJ(i)->mesh].convex,            \
      "convex mesh, cull back: bands only it reaches skip the depth test",                        \
      "not a convex mesh under cull back")                                                        \
    X(o_lights, "every light", fx_plan_object_lights(p, s, i) == FX_SHADE_ALL_LIGHTS,              \
      "no light is skipped for it", "a spot light's cone misses it: that light is skipped for it") \
    X(o_span, "phong span evaluator",                                                             \
      fx_plan_shading(p, OBJ(i)) == FX_SHADE_PHONG && p->shade.span_lights &&                     \
          (p->shade.specular_model == FX_SPECULAR_BLINN || rgb_zero(MAT(i)->specular)),           \
      "light samples interpolated, the normal per pixel",                                        \
      "not phong, or lights/model not covered: the general evaluator per pixel")

#define RULE_FN(fn, name, cond, yes, no)                                                          \
    static int fn(const fx_plan_t *p, const fx_scene_t *s, int i)                                 \
    {                                                                                             \
        (void)p;                                                                                  \
        (void)s;                                                                                  \
        (void)i;                                                                                  \
        return (cond) != 0;                                                                       \
    }
#define RULE_ROW(fn, name, cond, yes, no) {name, fn, yes, no},

FRAME_RULES(RULE_FN)
LIGHT_RULES(RULE_FN)
OBJECT_RULES(RULE_FN)
static const rule_t frame_rules[] = {FRAME_RULES(RULE_ROW)};
static const rule_t light_rules[] = {LIGHT_RULES(RULE_ROW)};
static const rule_t object_rules[] = {OBJECT_RULES(RULE_ROW)};
/* ---------------------------------------------------------------------- */

typedef struct line {
    char b[FX_EXPLAIN_LINE_MAX];
    int n;
} line_t;

static void put(line_t *l, const char *str)
{
    while (*str && l->n < FX_EXPLAIN_LINE_MAX - 1)
        l->b[l->n++] = *str++;
    l->b[l->n] = '\0';
}

static void put_int(line_t *l, long v)
{
    char d[24];
    int k = 0;
    unsigned long u = v < 0 ? 0ul - (unsigned long)v : (unsigned long)v;
    if (v < 0)
        put(l, "-");
    do {
        d[k++] = (char)('0' + u % 10u);
        u /= 10u;
    } while (u);
    while (k > 0) {
        char c[2] = {d[--k], '\0'};
        put(l, c);
    }
}

static void send(ex_t *e, line_t *l)
{
    e->emit(e->ctx, l->b);
    e->lines++;
}

/* "PREFIX: NAME: run (why)" or "... skip (why)" */
static void decide(ex_t *e, const char *prefix, const rule_t *r, int i)
{
    line_t l = {{0}, 0};
    int run = r->runs(e->p, e->s, i);
    const char *why = run ? r->why_run : r->why_skip;
    put(&l, prefix);
    put(&l, ": ");
    put(&l, r->name);
    put(&l, run ? ": run" : ": skip");
    if (!why && !run && r->runs == f_shadow)
        why = no_shadow_pass_why(e->s);
    if (why && *why) {
        put(&l, " (");
        put(&l, why);
        put(&l, ")");
    }
    send(e, &l);
}

static void prefix_of(line_t *l, const char *kind, int i, const char *what)
{
    put(l, kind);
    put(l, " ");
    put_int(l, i);
    put(l, " (");
    put(l, what);
    put(l, ")");
}

int fx_plan_explain(const fx_plan_t *p, const fx_scene_t *s, fx_explain_fn emit, void *ctx)
{
    ex_t e = {p, s, emit, ctx, 0};
    line_t l;

    if (!p || !s || !emit)
        return -EINVAL;
    for (size_t r = 0; r < sizeof frame_rules / sizeof frame_rules[0]; r++)
        decide(&e, "frame", &frame_rules[r], 0);
    if (p->nshadow) {
        l.n = 0;
        put(&l, "frame: shadow maps: ");
        put_int(&l, p->nshadow);
        put(&l, " of ");
        put_int(&l, p->shadow_size);
        put(&l, " x ");
        put_int(&l, p->shadow_size);
        put(&l, " texels, ");
        put_int(&l, casters(s));
        put(&l, " casting objects");
        send(&e, &l);
    }
    for (int i = 0; i < s->nlights; i++) {
        l.n = 0;
        l.b[0] = '\0';
        prefix_of(&l, "light", i, light_type_name[s->lights[i].type]);
        for (size_t r = 0; r < sizeof light_rules / sizeof light_rules[0]; r++)
            decide(&e, l.b, &light_rules[r], i);
    }
    for (int i = 0; i < s->nobjects; i++) {
        line_t v = {{0}, 0};
        l.n = 0;
        l.b[0] = '\0';
        prefix_of(&l, "object", i, s->meshes[s->objects[i].mesh].name);
        put(&v, l.b);
        put(&v, ": shading: ");
        put(&v, shading_name[fx_plan_shading(p, &s->objects[i])]);
        put(&v, p->shading_override >= 0 ? " (override)" : " (its own)");
        send(&e, &v);
        for (size_t r = 0; r < sizeof object_rules / sizeof object_rules[0]; r++)
            decide(&e, l.b, &object_rules[r], i);
    }
    return e.lines;
}
