/*
 * fixel plan explanation: what a frame will run and what it skips, and
 * why, as lines of text handed to a callback (no stdio in the core;
 * fixel-sim --plan prints them).
 *
 * Lines, in this order:
 *   frame: DECISION: run|skip (why)              once per frame
 *   light I (TYPE): DECISION: run|skip (why)     per light
 *   object I (MESH): DECISION: VALUE (why)       per object
 * Each decision is one row of a table in src/explain.c.
 */
#ifndef FIXEL_EXPLAIN_H
#define FIXEL_EXPLAIN_H

#include "fixel/plan.h"

/* Receives one line (NUL-terminated, no newline, at most
 * FX_EXPLAIN_LINE_MAX - 1 characters). */
typedef void (*fx_explain_fn)(void *ctx, const char *line);

#define FX_EXPLAIN_LINE_MAX 160

/* Explain the plan made for scene (fx_plan_init). Returns the number of
 * lines emitted, or -EINVAL for a NULL argument. */
int fx_plan_explain(const fx_plan_t *plan, const fx_scene_t *scene, fx_explain_fn emit, void *ctx);

#endif /* FIXEL_EXPLAIN_H */
