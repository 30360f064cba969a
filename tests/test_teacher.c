/* CUnit suite of the teacher models (docs/teacher.md): the person's squeeze, commitment and compliance release. */
#include <CUnit/CUnit.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dacpaint/config.h"
#include "dacpaint/config_map.h"
#include "dacpaint/experiment.h"
#include "dacpaint/rng.h"
#include "dacpaint/teacher.h"
#include "support/cu_run.h"

/* Exact delays and intensity: r_on = 15 samples, r_off = 10 samples, g = 0.9. */
static dp_teacher_params_t exact_person(void)
{
    dp_teacher_params_t p;
    dp_teacher_params_default(&p);
    p.model = DP_TEACHER_PERSON;
    p.delay_on[1] = 0.0;
    p.delay_off[1] = 0.0;
    p.intensity[1] = 0.0;
    return p;
}

static double step_at(dp_teacher_t *t, bool inside, double x, double y)
{
    const dp_teacher_obs_t o = {inside, {x, y}, {0.0, 0.0}};
    return dp_teacher_step(t, &o);
}

/* Steps n samples outside at a fixed pen position; returns the sample at which the grasp starts, or -1. */
static long grasp_after(dp_teacher_t *t, long n)
{
    for (long i = 0; i < n; i++) {
        bool before = dp_teacher_grasping(t);
        step_at(t, false, 0.06, 0.0);
        if (!before && dp_teacher_grasping(t))
            return i;
    }
    return -1;
}

/* US_n = g (1 - exp(-(n + 1) Ts / rise)) from the grasp on, against a double reference; rise = 0 is a step. */
static void test_person_rise(void)
{
    dp_teacher_params_t p = exact_person();
    p.rise = 0.3;
    dp_rng_t r;
    dp_rng_seed(&r, 3u, DP_RNG_STREAM_TEACHER);
    dp_teacher_t t;
    CU_ASSERT_EQUAL_FATAL(dp_teacher_init(&t, &p, &r), DP_OK);
    CU_ASSERT_EQUAL(grasp_after(&t, 15), -1); /* samples 0..14; the grasp is sample 15 */
    double max_err = 0.0, prev = 0.0;
    for (int n = 0; n < 100; n++) {
        double us = step_at(&t, false, 0.06, 0.0);
        double want = 0.9 * (1.0 - exp(-(n + 1) * 0.02 / 0.3));
        max_err = fmax(max_err, fabs(us - want));
        CU_ASSERT(us > prev); /* builds up, never jumps back */
        prev = us;
    }
    CU_ASSERT(max_err < 1e-12);
    CU_ASSERT(prev > 0.898 && prev <= 0.9); /* 2 s = 6.7 rise times: 0.9 (1 - 1.3e-3) */

    p.rise = 0.0;
    CU_ASSERT_EQUAL_FATAL(dp_teacher_init(&t, &p, &r), DP_OK);
    CU_ASSERT_EQUAL(grasp_after(&t, 40), 15);
    CU_ASSERT_EQUAL(step_at(&t, false, 0.06, 0.0), 0.9);
}

/* Commit: a crossing seen is grasped r_on later even when the pen came back at once; without, never. */
static void test_person_commit(void)
{
    dp_teacher_params_t p = exact_person();
    dp_rng_t r;
    dp_rng_seed(&r, 4u, DP_RNG_STREAM_TEACHER);
    dp_teacher_t t;
    for (int commit = 0; commit < 2; commit++) {
        p.commit = commit != 0;
        CU_ASSERT_EQUAL_FATAL(dp_teacher_init(&t, &p, &r), DP_OK);
        step_at(&t, true, 0.0, 0.0);
        step_at(&t, false, 0.06, 0.0); /* the crossing: sample 0 of the wait */
        long at = -1;
        for (long i = 1; i < 60 && at < 0; i++) {
            step_at(&t, true, 0.04, 0.0);
            if (dp_teacher_grasping(&t))
                at = i;
        }
        CU_ASSERT_EQUAL(at, commit ? 15 : -1);
        /* Back inside all along: the first sample after the grasp starts the release clock, r_off = 10 samples. */
        if (commit) {
            long rel = -1;
            for (long i = 0; i < 40 && rel < 0; i++)
                if (step_at(&t, true, 0.04, 0.0) == 0.0)
                    rel = i;
            CU_ASSERT_EQUAL(rel, 10);
        }
    }
    /* A missed crossing stays missed, committed or not. */
    p.commit = true;
    p.miss_prob = 1.0;
    CU_ASSERT_EQUAL_FATAL(dp_teacher_init(&t, &p, &r), DP_OK);
    CU_ASSERT_EQUAL(grasp_after(&t, 100), -1);
    CU_ASSERT_EQUAL(dp_teacher_stats(&t).misses, 1);
}

/* Compliance: outside but moving home faster than comply_speed runs the release clock; a stall restarts it. */
static void test_person_comply(void)
{
    dp_teacher_params_t p = exact_person();
    p.comply_speed = 0.05; /* m/s: 1 mm per 20 ms sample */
    dp_rng_t r;
    dp_rng_seed(&r, 5u, DP_RNG_STREAM_TEACHER);
    dp_teacher_t t;
    CU_ASSERT_EQUAL_FATAL(dp_teacher_init(&t, &p, &r), DP_OK);
    CU_ASSERT_EQUAL(grasp_after(&t, 40), 15);
    /* Moving away from home at 0.1 m/s: no release however long. */
    double x = 0.06;
    for (int i = 0; i < 50; i++) {
        x += 0.002;
        CU_ASSERT(step_at(&t, false, x, 0.0) > 0.0);
    }
    /* Moving home at 0.04 m/s (below comply_speed): none either. */
    for (int i = 0; i < 50; i++) {
        x -= 0.0008;
        CU_ASSERT(step_at(&t, false, x, 0.0) > 0.0);
    }
    /* Home at 0.1 m/s for 5 samples, a stall, then on: released 10 samples into the second stretch. */
    for (int i = 0; i < 5; i++) {
        x -= 0.002;
        CU_ASSERT(step_at(&t, false, x, 0.0) > 0.0);
    }
    CU_ASSERT(step_at(&t, false, x, 0.0) > 0.0);
    long rel = -1;
    for (long i = 0; i < 30 && rel < 0; i++) {
        x -= 0.002;
        if (step_at(&t, false, x, 0.0) == 0.0)
            rel = i;
    }
    CU_ASSERT_EQUAL(rel, 10);
    CU_ASSERT_EQUAL(dp_teacher_stats(&t).releases, 1);
    /* Sideways motion does not count, whatever its speed; a pen at home is judged by `inside` alone. */
    CU_ASSERT_EQUAL_FATAL(dp_teacher_init(&t, &p, &r), DP_OK);
    CU_ASSERT_EQUAL(grasp_after(&t, 40), 15);
    for (int i = 0; i < 50; i++)
        CU_ASSERT(step_at(&t, false, 0.06, 0.01 * i) > 0.0);
    for (int i = 0; i < 50; i++)
        CU_ASSERT(step_at(&t, false, 0.0, 0.0) > 0.0);
}

/* Insisting: ignored (outside, still), the squeeze grows from g toward 1; once the arm complies it stops growing. */
static void test_person_insist(void)
{
    dp_teacher_params_t p = exact_person();
    p.intensity[0] = 0.5;
    p.insist = 1.0;
    dp_rng_t r;
    dp_rng_seed(&r, 6u, DP_RNG_STREAM_TEACHER);
    dp_teacher_t t;
    CU_ASSERT_EQUAL_FATAL(dp_teacher_init(&t, &p, &r), DP_OK);
    CU_ASSERT_EQUAL(grasp_after(&t, 40), 15);
    double max_err = 0.0, us = 0.0;
    for (int n = 1; n <= 100; n++) {
        us = step_at(&t, false, 0.06, 0.0);
        max_err = fmax(max_err, fabs(us - (1.0 - 0.5 * exp(-n * 0.02 / 1.0))));
    }
    CU_ASSERT(max_err < 1e-12);
    for (int n = 0; n < 5; n++) /* inside: complying, the squeeze holds, the release clock runs */
        CU_ASSERT_EQUAL(step_at(&t, true, 0.0, 0.0), us);
    /* The step model never insists. */
    p.model = DP_TEACHER_STEP;
    CU_ASSERT_EQUAL_FATAL(dp_teacher_init(&t, &p, &r), DP_OK);
    CU_ASSERT_EQUAL(grasp_after(&t, 40), 15);
    for (int n = 0; n < 100; n++)
        CU_ASSERT_EQUAL(step_at(&t, false, 0.06, 0.0), 0.5);
}

/* With rise 0, no commit and comply_speed 0 the person is the step model, draw for draw; the step model reads
   nothing but `inside`. */
static void test_person_reduces_to_step(void)
{
    dp_teacher_params_t ps;
    dp_teacher_params_default(&ps);
    dp_teacher_params_t pp = ps;
    pp.model = DP_TEACHER_PERSON;
    ps.miss_prob = pp.miss_prob = 0.2;
    dp_rng_t r1, r2, r3, drive;
    dp_rng_seed(&r1, 11u, DP_RNG_STREAM_TEACHER);
    dp_rng_seed(&r2, 11u, DP_RNG_STREAM_TEACHER);
    dp_rng_seed(&r3, 11u, DP_RNG_STREAM_TEACHER);
    dp_rng_seed(&drive, 2u, 77u);
    dp_teacher_t a, b, c;
    CU_ASSERT_EQUAL_FATAL(dp_teacher_init(&a, &ps, &r1), DP_OK);
    CU_ASSERT_EQUAL_FATAL(dp_teacher_init(&b, &pp, &r2), DP_OK);
    CU_ASSERT_EQUAL_FATAL(dp_teacher_init(&c, &ps, &r3), DP_OK);
    int same = 1;
    long grasped = 0;
    for (long k = 0; k < 30000; k++) {
        bool in = (k / 25) % 3 != 0 || dp_rng_uniform(&drive) < 0.05;
        double x = dp_rng_uniform(&drive), y = dp_rng_uniform(&drive);
        double ua = step_at(&a, in, x, y), ub = step_at(&b, in, x, -y), uc = step_at(&c, in, 0.0, 0.0);
        same &= memcmp(&ua, &ub, sizeof ua) == 0 && memcmp(&ua, &uc, sizeof ua) == 0;
        grasped += ua > 0.0;
    }
    CU_ASSERT(same);
    CU_ASSERT(grasped > 1000);
}

static void test_person_invalid(void)
{
    dp_rng_t r;
    dp_rng_seed(&r, 1u, 1u);
    dp_teacher_t t;
    dp_teacher_params_t p = exact_person();
    CU_ASSERT_EQUAL(dp_teacher_init(&t, &p, &r), DP_OK);
    p.rise = -0.1;
    CU_ASSERT_EQUAL(dp_teacher_init(&t, &p, &r), DP_E_RANGE);
    p = exact_person();
    p.comply_speed = -1e-3;
    CU_ASSERT_EQUAL(dp_teacher_init(&t, &p, &r), DP_E_RANGE);
    p = exact_person();
    p.rise = NAN;
    CU_ASSERT_EQUAL(dp_teacher_init(&t, &p, &r), DP_E_NOTFINITE);
    p = exact_person();
    p.comply_speed = INFINITY;
    CU_ASSERT_EQUAL(dp_teacher_init(&t, &p, &r), DP_E_NOTFINITE);
    p = exact_person();
    p.insist = -1.0;
    CU_ASSERT_EQUAL(dp_teacher_init(&t, &p, &r), DP_E_RANGE);
    p = exact_person();
    p.model = (dp_teacher_model_t)7;
    CU_ASSERT_EQUAL(dp_teacher_init(&t, &p, &r), DP_E_RANGE);
}

/* configs/paper.yaml loads, maps to the person model, and its runs keep the feedback cut (study targets). */
static void test_paper_config(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    dp_error_t err;
    CU_ASSERT_EQUAL_FATAL(dp_config_load_file(&cfg, "configs/paper.yaml", &err), 0);
    CU_ASSERT_EQUAL_FATAL(dp_config_check(&cfg, &err), 0);
    dp_teacher_params_t p;
    dp_config_map_teacher(&cfg, &p);
    CU_ASSERT(p.model == DP_TEACHER_PERSON && p.commit && p.rise == 0.0 && p.comply_speed == 0.0 && p.insist == 3.0);
    CU_ASSERT(cfg.smooth_retarget);
    CU_ASSERT(p.delay_off[0] == 0.26 && p.intensity[0] == 0.4 && p.intensity[1] == 0.2);
}

int main(void)
{
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite("teacher", NULL, NULL);
    if (!s)
        return 1;
    CU_add_test(s, "person: the squeeze builds up", test_person_rise);
    CU_add_test(s, "person: commits to a seen crossing", test_person_commit);
    CU_add_test(s, "person: lets go when the arm complies", test_person_comply);
    CU_add_test(s, "person: squeezes harder while ignored", test_person_insist);
    CU_add_test(s, "person: reduces to the step model, draw for draw", test_person_reduces_to_step);
    CU_add_test(s, "person: invalid parameters", test_person_invalid);
    CU_add_test(s, "paper.yaml: the person model", test_paper_config);
    return dp_cu_run();
}
