/* The C floor of `matpg bench`: recorded episodes replayed with mj_step, in C.
 *
 * Usage: bench_loop MODEL.mjb EPISODES.bin [STATES.bin]
 *
 * The same loop as the Python floor (matpg/bench.py, _floor): per episode, set the
 * start state (mj_resetData, the recorded qpos and qvel, mj_forward), then per control
 * step copy the recorded action into ctrl, call mj_step frame_skip times and copy the
 * observation out. Only that loop is timed (monotonic and process CPU clocks). Prints one
 * JSON line {"steps", "seconds", "cpu_seconds", "mujoco"}; with STATES.bin, writes each
 * episode's final qpos and qvel there (float64), for the bit-for-bit test.
 *
 * EPISODES.bin (native byte order, written by matpg/cloop.py):
 *   int64 header[14]: magic, version, n_episodes, frame_skip, nq, nv, nu, nbody, ngeom,
 *     nbvh, qpos_from, n_qpos, n_qvel, tail: the observation is qpos[qpos_from:+n_qpos],
 *     then qvel[:n_qvel], then, if tail == 1, the obstacle env's (index, centre - x or 0);
 *   per episode: int64 length, int64 flags (which model arrays follow: 1 body_pos, 2
 *     geom_pos, 4 bvh_aabb), float64 qpos[nq], qvel[nv], [body_pos[3 nbody]],
 *     [geom_pos[3 ngeom]], [bvh_aabb[6 nbvh]], index, centre, actions[length nu]. The
 *     arrays given are copied into the model before the episode (where its obstacle is).
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <mujoco/mujoco.h>

#define MAGIC 0x6d617470676331LL /* "matpgc1" */
#define VERSION 2

typedef struct {
  int64_t length, flags;
  double *qpos, *qvel, *body_pos, *geom_pos, *bvh_aabb, index, centre, *actions;
} Episode;

static void die(const char* message) {
  fprintf(stderr, "bench_loop: %s\n", message);
  exit(2);
}

static void read_exact(FILE* f, void* out, size_t bytes) {
  if (bytes && fread(out, 1, bytes, f) != bytes) die("truncated episode file");
}

static double* read_doubles(FILE* f, int64_t n) {
  double* out = malloc(sizeof(double) * (n > 0 ? n : 1));
  if (!out) die("out of memory");
  read_exact(f, out, sizeof(double) * n);
  return out;
}

static double seconds(clockid_t clock) {
  struct timespec t;
  clock_gettime(clock, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4) die("usage: bench_loop MODEL.mjb EPISODES.bin [STATES.bin]");
  if (mj_version() != mjVERSION_HEADER) die("MuJoCo library and headers differ");
  mjModel* m = mj_loadModel(argv[1], NULL);
  if (!m) die("cannot load the model");
  mjData* d = mj_makeData(m);

  FILE* f = fopen(argv[2], "rb");
  if (!f) die("cannot open the episode file");
  int64_t h[14];
  read_exact(f, h, sizeof h);
  if (h[0] != MAGIC || h[1] != VERSION) die("not an episode file of this version");
  int64_t n_episodes = h[2], frame_skip = h[3];
  int64_t qpos_from = h[10], n_qpos = h[11], n_qvel = h[12], tail = h[13];
  if (h[4] != m->nq || h[5] != m->nv || h[6] != m->nu || h[7] != m->nbody ||
      h[8] != m->ngeom || h[9] != m->nbvh)
    die("the episode file does not match the model");
  if (qpos_from < 0 || qpos_from + n_qpos > m->nq || n_qvel > m->nv) die("bad observation");
  Episode* episodes = calloc(n_episodes > 0 ? n_episodes : 1, sizeof(Episode));
  if (!episodes) die("out of memory");
  for (int64_t e = 0; e < n_episodes; e++) {
    Episode* ep = &episodes[e];
    read_exact(f, &ep->length, sizeof(int64_t));
    read_exact(f, &ep->flags, sizeof(int64_t));
    ep->qpos = read_doubles(f, m->nq);
    ep->qvel = read_doubles(f, m->nv);
    ep->body_pos = (ep->flags & 1) ? read_doubles(f, 3 * (int64_t)m->nbody) : NULL;
    ep->geom_pos = (ep->flags & 2) ? read_doubles(f, 3 * (int64_t)m->ngeom) : NULL;
    ep->bvh_aabb = (ep->flags & 4) ? read_doubles(f, 6 * (int64_t)m->nbvh) : NULL;
    read_exact(f, &ep->index, sizeof(double));
    read_exact(f, &ep->centre, sizeof(double));
    ep->actions = read_doubles(f, ep->length * m->nu);
  }
  fclose(f);

  int64_t n_obs = n_qpos + n_qvel + (tail ? 2 : 0);
  double* obs = malloc(sizeof(double) * (n_obs > 0 ? n_obs : 1));
  volatile double sink = 0.0; /* keeps the observation copy from being optimised away */
  int64_t steps = 0;
  double wall = 0.0, cpu = 0.0;
  FILE* states = argc == 4 ? fopen(argv[3], "wb") : NULL;
  if (argc == 4 && !states) die("cannot write the states file");
  for (int64_t e = 0; e < n_episodes; e++) {
    Episode* ep = &episodes[e];
    if (ep->body_pos) memcpy(m->body_pos, ep->body_pos, sizeof(double) * 3 * m->nbody);
    if (ep->geom_pos) memcpy(m->geom_pos, ep->geom_pos, sizeof(double) * 3 * m->ngeom);
    if (ep->bvh_aabb) memcpy(m->bvh_aabb, ep->bvh_aabb, sizeof(double) * 6 * m->nbvh);
    mj_resetData(m, d);
    memcpy(d->qpos, ep->qpos, sizeof(double) * m->nq);
    memcpy(d->qvel, ep->qvel, sizeof(double) * m->nv);
    mj_forward(m, d);
    double start = seconds(CLOCK_MONOTONIC), start_cpu = seconds(CLOCK_PROCESS_CPUTIME_ID);
    for (int64_t t = 0; t < ep->length; t++) {
      memcpy(d->ctrl, ep->actions + t * m->nu, sizeof(double) * m->nu);
      for (int64_t k = 0; k < frame_skip; k++) mj_step(m, d);
      memcpy(obs, d->qpos + qpos_from, sizeof(double) * n_qpos);
      memcpy(obs + n_qpos, d->qvel, sizeof(double) * n_qvel);
      if (tail) {
        obs[n_qpos + n_qvel] = ep->index;
        obs[n_qpos + n_qvel + 1] = ep->index < 0 ? 0.0 : ep->centre - d->qpos[0];
      }
      sink += obs[n_obs - 1];
    }
    wall += seconds(CLOCK_MONOTONIC) - start;
    cpu += seconds(CLOCK_PROCESS_CPUTIME_ID) - start_cpu;
    steps += ep->length;
    if (states) {
      fwrite(d->qpos, sizeof(double), m->nq, states);
      fwrite(d->qvel, sizeof(double), m->nv, states);
    }
  }
  if (states && fclose(states) != 0) die("cannot write the states file");
  printf("{\"steps\": %lld, \"seconds\": %.9f, \"cpu_seconds\": %.9f, \"mujoco\": \"%s\"}\n",
         (long long)steps, wall, cpu, mj_versionString());
  mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}
