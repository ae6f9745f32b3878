/* planscope's C ABI, generated from capi/src by cbindgen: do not edit (see capi/tests/header.rs). */

#ifndef PLANSCOPE_H
#define PLANSCOPE_H

#include <stddef.h>
#include <stdint.h>

// The most coordinates a configuration may have (planscope's reader refuses more).
#define PLANSCOPE_MAX_COORDS 4096

// An open log (from [`planscope_log_open`]); [`planscope_log_close`] finishes and frees it.
typedef struct PlanscopeLog PlanscopeLog;

// An open problem (from [`planscope_problem_open`]).
typedef struct PlanscopeProblem PlanscopeProblem;

#ifdef __cplusplus
extern "C" {
#endif // __cplusplus

// The last error of the calling thread, as one line (empty if none); valid until the thread's
// next failing call.
const char *planscope_last_error(void);

// Opens a log at `path` for the run of `planner` (its name as the log records it, e.g.
// `ompl-rrtconnect`) with `seed` on `problem`, which the log embeds; `expansion_step` is a
// tree planner's step in the problem's metric, or NaN. NULL on failure (see
// `planscope_last_error`): a log is not written over the problem's own files, a directory or a
// device, nor over a file another process is writing; an earlier log at `path` is replaced.
//
// # Safety
// `path` and `planner` are NUL-terminated strings; `problem` is a live problem.
struct PlanscopeLog *planscope_log_open(const char *path,
                                        const struct PlanscopeProblem *problem,
                                        const char *planner,
                                        uint64_t seed,
                                        double expansion_step);

// Starts the planner's next iteration; returns its number (0 on failure).
//
// # Safety
// `log` is a live log.
uint64_t planscope_log_iteration(struct PlanscopeLog *log);

// A configuration the planner drew and checked (`valid` 0 or 1) with `checks` collision checks,
// for `purpose` (`node`, `state`, ...), at `at_ns` nanoseconds since the run started (never
// before the previous event). Returns its sample id, or -1.
//
// # Safety
// `log` is a live log; `q` points to `n` doubles; `purpose` is a NUL-terminated string.
int64_t planscope_log_sample(struct PlanscopeLog *log,
                             const double *q,
                             size_t n,
                             int32_t valid,
                             uint64_t checks,
                             const char *purpose,
                             uint64_t at_ns);

// A node at `q`: from sample `sample` (-1: none), in tree `tree` (-1: a roadmap node; every
// node of a log names a tree, or none does) with parent `parent` (-1: none). Returns its id,
// or -1.
//
// # Safety
// `log` is a live log; `q` points to `n` doubles.
int64_t planscope_log_node(struct PlanscopeLog *log,
                           const double *q,
                           size_t n,
                           int64_t sample,
                           int64_t tree,
                           int64_t parent,
                           uint64_t at_ns);

// One local-planner call from node `from` to node `to` (or, with `to` = -1, towards `target`,
// `n` doubles; NULL when `to` is a node), `success` and `added` 0 or 1, with `checks`
// collision checks and the motion's `length` in the problem's metric. 0, or -1.
//
// # Safety
// `log` is a live log; `target` is NULL or points to `n` doubles; `purpose` is a
// NUL-terminated string.
int32_t planscope_log_edge(struct PlanscopeLog *log,
                           int64_t from,
                           int64_t to,
                           const double *target,
                           size_t n,
                           int32_t success,
                           int32_t added,
                           uint64_t checks,
                           double length,
                           const char *purpose,
                           uint64_t at_ns);

// A tree growth attempt from node `site` towards `target` (`n` doubles): `outcome` 0 reached,
// 1 advanced, 2 trapped; `step` its length; `tree` the site's tree (-1: none); `new_node` the
// node it added (-1: none). 0, or -1.
//
// # Safety
// `log` is a live log; `target` points to `n` doubles.
int32_t planscope_log_growth(struct PlanscopeLog *log,
                             int64_t site,
                             const double *target,
                             size_t n,
                             int32_t outcome,
                             double step,
                             int64_t tree,
                             int64_t new_node,
                             uint64_t at_ns);

// The witness query `start-goal` (the problem's start and goal) answered by the `count` node
// ids at `path` (0: not solved), of total `length`. 0, or -1.
//
// # Safety
// `log` is a live log; `path` points to `count` node ids (or is NULL when `count` is 0).
int32_t planscope_log_query(struct PlanscopeLog *log,
                            const uint64_t *path,
                            size_t count,
                            double length,
                            uint64_t at_ns);

// Finishes the log (`/run/end` with `stop_reason`: nodes, iterations, time, solved,
// interrupted, planner, or anything else as `other`; the run's `total_ns`, at least the last
// event's time) and frees it. 0, or -1 if the file could not be finished.
//
// # Safety
// `log` is NULL or a live log, not used after this call; `stop_reason` is a NUL-terminated
// string or NULL (`interrupted`).
int32_t planscope_log_close(struct PlanscopeLog *log, const char *stop_reason, uint64_t total_ns);

// Opens the problem file at `path` (planscope's TOML, or OMPL.app's `.cfg` with its meshes);
// NULL on failure (see `planscope_last_error`). Free it with [`planscope_problem_free`].
//
// # Safety
// `path` is a NUL-terminated string.
struct PlanscopeProblem *planscope_problem_open(const char *path);

// Frees a problem (NULL is ignored). Logs opened on it must be closed first.
//
// # Safety
// `p` is NULL or came from [`planscope_problem_open`] and was not freed.
void planscope_problem_free(struct PlanscopeProblem *p);

// Coordinates of a configuration: x y theta (planar rigid body), x y z qx qy qz qw (spatial),
// then joint angles. 0 if `p` is NULL.
//
// # Safety
// `p` is NULL or a live problem.
size_t planscope_problem_coords(const struct PlanscopeProblem *p);

// Translation axes of the base: 2 (planar) or 3 (spatial); 0 if `p` is NULL.
//
// # Safety
// `p` is NULL or a live problem.
size_t planscope_problem_translation_axes(const struct PlanscopeProblem *p);

// Writes the bounds of the `n` translation axes to `low` and `high`; 0, or -1 on failure.
//
// # Safety
// `p` is a live problem; `low` and `high` point to `n` writable doubles.
int32_t planscope_problem_bounds(const struct PlanscopeProblem *p,
                                 double *low,
                                 double *high,
                                 size_t n);

// Writes the problem's start (`goal` = 0) or goal (`goal` = 1) configuration, `n`
// coordinates, to `q`; 0, or -1 if the problem has none or `n` is not its coordinates.
//
// # Safety
// `p` is a live problem; `q` points to `n` writable doubles.
int32_t planscope_problem_end(const struct PlanscopeProblem *p, int32_t goal, double *q, size_t n);

// Whether `q` (`n` coordinates) is within bounds and collision-free: 1 valid, 0 not, -1 on
// failure (a wrong length, a non-finite value).
//
// # Safety
// `p` is a live problem; `q` points to `n` readable doubles.
int32_t planscope_problem_is_valid(const struct PlanscopeProblem *p, const double *q, size_t n);

// The distance from `a` to `b` (`n` coordinates each) in the problem's metric; NaN on failure.
//
// # Safety
// `p` is a live problem; `a` and `b` point to `n` readable doubles.
double planscope_problem_distance(const struct PlanscopeProblem *p,
                                  const double *a,
                                  const double *b,
                                  size_t n);

#ifdef __cplusplus
}  // extern "C"
#endif  // __cplusplus

#endif  /* PLANSCOPE_H */
