/* A C client of the Foresight C ABI: loads a model, runs feed-forward over a buffer, streams
 * it one window per tick, and checks every number against the values the Rust side computed
 * with the deploy crate (bit for bit), plus the error paths. Built and run by
 * crates/foresight-c/tests/c_client.rs with the system `cc`.
 *
 * Usage: client MODEL FORWARD_MODEL DATA
 * DATA: uint64 T, uint64 N, then doubles: pos, vel, acc (T x N each), feed-forward cmd_pos,
 * cmd_vel, cmd_acc (T x N each), its clamp count, a second desired pos, vel, acc inside the
 * joint limits and its raw cmd_pos, raw cmd_vel (T x N each; the raw cmd_acc is the desired
 * acc), the streamed commands ((T - 1) x 3N, with the end set), their clamp count, the first
 * trajectory's final deceleration (s) and the points of one stream window. The first trajectory swings past the limits: its raw commands are
 * refused. */

#include "foresight.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int checks = 0, failures = 0;

#define CHECK(cond, what)                                                         \
    do {                                                                          \
        checks++;                                                                 \
        if (!(cond)) {                                                            \
            failures++;                                                           \
            fprintf(stderr, "FAIL %s:%d: %s (%s)\n", __FILE__, __LINE__, (what), \
                    fs_last_error() ? fs_last_error() : "no error message");     \
        }                                                                         \
    } while (0)

static double *take(FILE *f, size_t n) {
    double *v = malloc(n * sizeof(double) + 1);
    if (!v || fread(v, sizeof(double), n, f) != n) {
        fprintf(stderr, "short data file\n");
        exit(2);
    }
    return v;
}

static int same(const double *a, const double *b, size_t n) {
    return memcmp(a, b, n * sizeof(double)) == 0;
}

static int says(const char *needle) {
    const char *e = fs_last_error();
    return e != NULL && strstr(e, needle) != NULL;
}

int main(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: client MODEL FORWARD_MODEL DATA\n");
        return 2;
    }
    FILE *f = fopen(argv[3], "rb");
    uint64_t dims[2];
    if (!f || fread(dims, sizeof(uint64_t), 2, f) != 2) {
        fprintf(stderr, "cannot read %s\n", argv[3]);
        return 2;
    }
    size_t t_len = (size_t)dims[0], n = (size_t)dims[1], tn = t_len * n;
    double *pos = take(f, tn), *vel = take(f, tn), *acc = take(f, tn);
    double *ff_pos = take(f, tn), *ff_vel = take(f, tn), *ff_acc = take(f, tn);
    double *ff_clamped = take(f, 1);
    double *tame_pos = take(f, tn), *tame_vel = take(f, tn), *tame_acc = take(f, tn);
    double *raw_pos = take(f, tn), *raw_vel = take(f, tn);
    double *steps = take(f, (t_len - 1) * 3 * n), *step_clamped = take(f, 1);
    double *stream = take(f, 2);
    fclose(f);

    FsModel *model = NULL;
    CHECK(fs_model_load(argv[1], &model) == FS_OK, "load the model");
    if (!model) return 1;
    CHECK(fs_model_joint_count(model) == n, "joint count");
    CHECK(strcmp(fs_model_joint_name(model, 0), "j0") == 0, "first joint name");
    CHECK(fs_model_joint_name(model, n) == NULL, "no joint past the last");
    CHECK(fs_model_dt(model) == 0.05, "dt");
    FsJointLimit limit;
    CHECK(fs_model_limit(model, 0, &limit) == FS_OK, "limit of joint 0");
    CHECK(limit.lower == -2.0 && limit.upper == 2.0 && limit.velocity == 1.5, "limit values");
    CHECK(isnan(limit.acceleration), "no acceleration limit is NaN");
    CHECK(fs_model_limit(model, n, &limit) == FS_ERR_SIZE && says("joint 7"), "limit past the last");

    /* Feed-forward over a buffer, filtered and raw. */
    double *cmd_pos = malloc(tn * sizeof(double)), *cmd_vel = malloc(tn * sizeof(double));
    double *cmd_acc = malloc(tn * sizeof(double));
    size_t clamped = 12345;
    CHECK(fs_feedforward(model, t_len, pos, vel, acc, false, cmd_pos, cmd_vel, cmd_acc,
                         &clamped) == FS_OK,
          "feedforward");
    CHECK(same(cmd_pos, ff_pos, tn) && same(cmd_vel, ff_vel, tn) && same(cmd_acc, ff_acc, tn),
          "feedforward commands");
    CHECK(!same(cmd_acc, acc, tn), "feedforward's acceleration matches its velocity command");
    CHECK((double)clamped == ff_clamped[0] && clamped > 0, "feedforward clamp count");
    CHECK(fs_feedforward(model, t_len, pos, vel, acc, true, cmd_pos, cmd_vel, cmd_acc,
                         &clamped) ==
                  FS_ERR_INVALID && says("outside its limits"),
          "raw commands outside the limits refused");
    CHECK(fs_feedforward(model, t_len, tame_pos, tame_vel, tame_acc, true, cmd_pos, cmd_vel,
                         cmd_acc, &clamped) == FS_OK,
          "raw feedforward");
    CHECK(same(cmd_pos, raw_pos, tn) && same(cmd_vel, raw_vel, tn) &&
              same(cmd_acc, tame_acc, tn) && clamped == 0,
          "raw commands");
    CHECK(fs_feedforward(model, t_len, pos, NULL, acc, false, cmd_pos, cmd_vel, cmd_acc, NULL) ==
                  FS_ERR_NULL && says("argument `vel` is NULL"),
          "NULL velocities");
    CHECK(fs_feedforward(model, t_len, pos, vel, acc, false, cmd_pos, cmd_vel, NULL, NULL) ==
                  FS_ERR_NULL && says("argument `cmd_acc` is NULL"),
          "NULL acceleration output");

    /* Streaming: pass 0 by windows, pass 1 by points; both from rest, with the end set. */
    FsStepper *stepper = NULL;
    CHECK(fs_stepper_new(model, &stepper) == FS_OK, "stepper");
    if (!stepper) return 1;
    size_t points = fs_stepper_points(stepper), wl = 3 * n * points;
    CHECK((double)points == stream[1] && points == 5, "points of a window");
    double *window = malloc(wl * sizeof(double)), *cmd = malloc(3 * n * sizeof(double));
    double *rows = malloc(3 * points * n * sizeof(double));
    for (int pass = 0; pass < 2; pass++) {
        fs_stepper_reset(stepper);
        /* Pass 0 gives the deceleration, pass 1 lets the library measure it from vel. */
        CHECK((pass == 0 ? fs_stepper_set_end(stepper, t_len, stream[0])
                         : fs_stepper_set_end_for(stepper, t_len, n, vel)) == FS_OK,
              "set the end");
        size_t total = 0, c = 0;
        int all_same = 1;
        for (size_t t = 0; t + 1 < t_len; t++) {
            /* The points t ... t + points - 1, the final point repeated past the end. */
            for (size_t p = 0; p < points; p++) {
                size_t row = t + p < t_len ? t + p : t_len - 1;
                const double *parts[3] = {pos + row * n, vel + row * n, acc + row * n};
                for (int k = 0; k < 3; k++) {
                    memcpy(window + (3 * p + k) * n, parts[k], n * sizeof(double));
                    memcpy(rows + (k * points + p) * n, parts[k], n * sizeof(double));
                }
            }
            int rc;
            if (pass == 0) {
                rc = fs_stepper_step(stepper, window, wl, cmd, 3 * n, &c);
            } else {
                rc = fs_stepper_step_points(stepper, points, n, rows, rows + points * n,
                                            rows + 2 * points * n, cmd, 3 * n, &c);
            }
            all_same &= rc == FS_OK && same(cmd, steps + t * 3 * n, 3 * n);
            total += c;
        }
        CHECK(all_same, pass == 0 ? "streamed commands by window" : "streamed commands by points");
        CHECK((double)total == step_clamped[0], "streamed clamp count");
    }
    CHECK(fs_stepper_set_end(stepper, t_len, stream[0]) == FS_ERR_INVALID &&
              says("too late"),
          "an end set too late");
    fs_stepper_reset(stepper);
    CHECK(fs_stepper_set_end(stepper, 1, 0.5) == FS_ERR_INVALID && says("fewer than 2 points"),
          "an end of one point");
    CHECK(fs_stepper_set_end(stepper, t_len, NAN) == FS_ERR_INVALID, "a NaN deceleration");
    CHECK(fs_stepper_set_end(NULL, t_len, 0.5) == FS_ERR_NULL, "a NULL stepper's end");
    CHECK(fs_stepper_set_end_for(stepper, t_len, n - 1, vel) == FS_ERR_SIZE &&
              says("the model has 7 joints"),
          "velocities of too few joints");
    CHECK(fs_stepper_set_end_for(stepper, t_len, n, NULL) == FS_ERR_NULL, "NULL velocities");
    CHECK(fs_stepper_points(NULL) == 0, "a NULL stepper's points");

    /* Faults of a step: each named, none fatal. */
    window[3] = NAN;
    CHECK(fs_stepper_step(stepper, window, wl, cmd, 3 * n, NULL) == FS_ERR_NON_FINITE &&
              says("non-finite value in input window at row 0, column 3"),
          "a NaN in the window");
    CHECK(fs_stepper_step(stepper, window, wl - 1, cmd, 3 * n, NULL) == FS_ERR_SIZE &&
              says("window of 104 and output of 21 values; the model needs 105 and 21"),
          "a short window");
    CHECK(fs_stepper_step_points(stepper, points - 1, n, rows, rows, rows, cmd, 3 * n, NULL) ==
                  FS_ERR_SIZE && says("4 desired points do not fill a window of 105 values"),
          "too few points");
    CHECK(fs_stepper_step_points(stepper, points, n - 1, rows, rows, rows, cmd, 3 * n, NULL) ==
                  FS_ERR_SIZE && says("the model has 7 joints"),
          "too few joints");
    CHECK(fs_stepper_step(NULL, window, wl, cmd, 3 * n, NULL) == FS_ERR_NULL &&
              says("argument `stepper` is NULL"),
          "a NULL stepper");

    /* Files that are not usable models. */
    FsModel *none = NULL;
    CHECK(fs_model_load("/nonexistent/m.safetensors", &none) == FS_ERR_IO &&
              says("/nonexistent/m.safetensors") && none == NULL,
          "a missing file");
    CHECK(fs_model_load(argv[3], &none) == FS_ERR_MODEL && none == NULL, "not a model file");
    FsModel *fin = NULL;
    FsStepper *fin_stepper = NULL;
    CHECK(fs_model_load(argv[2], &fin) == FS_OK, "load a forward model");
    CHECK(fs_stepper_new(fin, &fin_stepper) == FS_ERR_FORWARD_MODEL && fin_stepper == NULL &&
              says("forward model"),
          "a forward model streams no commands");
    CHECK(fs_feedforward(fin, t_len, pos, vel, acc, false, cmd_pos, cmd_vel, cmd_acc, NULL) ==
              FS_ERR_FORWARD_MODEL,
          "a forward model gives no feed-forward");

    fs_stepper_free(stepper);
    fs_model_free(fin);
    fs_model_free(model);
    fs_model_free(NULL);
    fs_stepper_free(NULL);
    printf("c client: %d passed, %d failed\n", checks - failures, failures);
    free(pos), free(vel), free(acc), free(ff_pos), free(ff_vel), free(ff_acc), free(ff_clamped);
    free(tame_pos), free(tame_vel), free(tame_acc), free(raw_pos), free(raw_vel);
    free(steps), free(step_clamped), free(stream), free(rows);
    free(cmd_pos), free(cmd_vel), free(cmd_acc), free(window), free(cmd);
    return failures == 0 ? 0 : 1;
}
