/* CUnit suite of the planar iCub arm: FK/Jacobian, analytic IK against independent references, area check, min-jerk
 * controller. */
#include <CUnit/CUnit.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "dacpaint/icub_kin.h"
#include "support/cu_run.h"
#include "support/icub_kin_ref.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

/* Default working area, shoulder frame, m (model.md §1). */
static const double ORIGIN[2] = {0.235, 0.0};
static const double SIZE[2] = {0.15, 0.30};

/* Deterministic test randomness (splitmix64); no dependence on other modules. */
static uint64_t rng_state;
static double urand(void)
{
    uint64_t z = (rng_state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return (double)(z >> 11) * (1.0 / 9007199254740992.0);
}
static double urange(double lo, double hi)
{
    return lo + (hi - lo) * urand();
}

static double wrap(double a)
{
    return remainder(a, 2.0 * PI);
}

static double tip_error(const dp_kin_arm_t *arm, const double q[3], const double p[2])
{
    double t[2];
    dp_kin_fk(arm, q, t);
    return hypot(t[0] - p[0], t[1] - p[1]);
}

static bool finite3(const double q[3])
{
    return isfinite(q[0]) && isfinite(q[1]) && isfinite(q[2]);
}

/* A point of the default area grown by m, uniformly. */
static void random_area_point(double m, double p[2])
{
    p[0] = urange(ORIGIN[0] - 0.5 * SIZE[0] - m, ORIGIN[0] + 0.5 * SIZE[0] + m);
    p[1] = urange(ORIGIN[1] - 0.5 * SIZE[1] - m, ORIGIN[1] + 0.5 * SIZE[1] + m);
}

static void test_arm_check(void)
{
    dp_kin_arm_t a;
    dp_kin_arm_default(&a);
    CU_ASSERT_EQUAL(dp_kin_arm_check(&a), DP_OK);
    CU_ASSERT(a.links[0] == 0.152 && a.links[1] == 0.141 && a.links[2] == 0.0625);
    CU_ASSERT_DOUBLE_EQUAL(a.q_min[1], 5.5 * DEG, 1e-15);
    CU_ASSERT_DOUBLE_EQUAL(a.q_max[1], 106.0 * DEG, 1e-15);
    dp_kin_arm_t b = a;
    b.q_min[1] = -0.1; /* both elbow branches */
    CU_ASSERT_EQUAL(dp_kin_arm_check(&b), DP_E_RANGE);
    b = a;
    b.q_max[2] = 4.0; /* wrist past pi */
    CU_ASSERT_EQUAL(dp_kin_arm_check(&b), DP_E_RANGE);
    b = a;
    b.q_min[0] = b.q_max[0];
    CU_ASSERT_EQUAL(dp_kin_arm_check(&b), DP_E_RANGE);
    b = a;
    b.links[1] = 0.0;
    CU_ASSERT_EQUAL(dp_kin_arm_check(&b), DP_E_RANGE);
    b = a;
    b.links[2] = NAN;
    CU_ASSERT_EQUAL(dp_kin_arm_check(&b), DP_E_NOTFINITE);
}

static void test_fk_jacobian(void)
{
    dp_kin_arm_t a;
    dp_kin_arm_default(&a);
    const double l = a.links[0] + a.links[1] + a.links[2];
    double t[2];
    const double q0[3] = {0, 0, 0}, q90[3] = {PI / 2, 0, 0}, qf[3] = {0, PI / 2, PI / 2};
    dp_kin_fk(&a, q0, t);
    CU_ASSERT_DOUBLE_EQUAL(t[0], l, 1e-15);
    CU_ASSERT_DOUBLE_EQUAL(t[1], 0.0, 1e-15);
    dp_kin_fk(&a, q90, t);
    CU_ASSERT_DOUBLE_EQUAL(t[0], 0.0, 1e-15);
    CU_ASSERT_DOUBLE_EQUAL(t[1], l, 1e-15);
    dp_kin_fk(&a, qf, t);
    CU_ASSERT_DOUBLE_EQUAL(t[0], a.links[0] - a.links[2], 1e-15);
    CU_ASSERT_DOUBLE_EQUAL(t[1], a.links[1], 1e-15);

    /* Against central differences of the FK. */
    rng_state = 11;
    double worst = 0.0;
    for (int n = 0; n < 200; n++) {
        double q[3] = {urange(-PI, PI), urange(-PI, PI), urange(-PI, PI)}, J[2][3];
        dp_kin_jacobian(&a, q, J);
        for (int j = 0; j < 3; j++) {
            const double h = 1e-6;
            double qp[3] = {q[0], q[1], q[2]}, qm[3] = {q[0], q[1], q[2]}, tp[2], tm[2];
            qp[j] += h;
            qm[j] -= h;
            dp_kin_fk(&a, qp, tp);
            dp_kin_fk(&a, qm, tm);
            for (int r = 0; r < 2; r++)
                worst = fmax(worst, fabs(J[r][j] - (tp[r] - tm[r]) / (2.0 * h)));
        }
    }
    CU_ASSERT(worst < 1e-8);
}

static void test_roundtrip_grid(void)
{
    /* 1 mm grid of the area, walked row by row so that the hand angle carries over as along a path. */
    dp_kin_arm_t a;
    dp_kin_arm_default(&a);
    const int nx = 151, ny = 301;
    double worst = 0.0, phi = 0.0;
    long bad = 0, n = 0;
    for (int i = 0; i < nx; i++)
        for (int k = 0; k < ny; k++) {
            int kk = (i & 1) ? ny - 1 - k : k;
            double p[2] = {0.16 + 0.15 * i / (nx - 1), -0.15 + 0.30 * kk / (ny - 1)}, q[3];
            dp_kin_status_t st = dp_kin_ik(&a, p, phi, q);
            if (st != DP_KIN_OK || !dp_kin_within_limits(&a, q) || !finite3(q))
                bad++;
            worst = fmax(worst, tip_error(&a, q, p));
            phi = q[0] + q[1] + q[2];
            n++;
        }
    /* Fixed previous hand angles all round the circle: the IK must find an admissible one anyway. */
    for (int f = -6; f < 6; f++)
        for (int i = 0; i <= 30; i++)
            for (int k = 0; k <= 60; k++) {
                double p[2] = {0.16 + 0.005 * i, -0.15 + 0.005 * k}, q[3];
                if (dp_kin_ik(&a, p, f * PI / 6, q) != DP_KIN_OK || !dp_kin_within_limits(&a, q))
                    bad++;
                worst = fmax(worst, tip_error(&a, q, p));
                n++;
            }
    printf("\n    %ld solves, worst tip error %.2g m", n, worst);
    CU_ASSERT_EQUAL(bad, 0);
    CU_ASSERT(worst <= 1e-6);
    CU_ASSERT(worst <= 1e-12); /* what closed form should give; 1e-6 is the requirement */
}

static void test_against_dls(void)
{
    dp_kin_arm_t a;
    dp_kin_arm_default(&a);
    const double q_mid[3] = {0.0, 0.5 * (a.q_min[1] + a.q_max[1]), 0.5 * (a.q_min[2] + a.q_max[2])};
    const double lo_wide[3] = {-4.0 * PI, -4.0 * PI, -4.0 * PI}, hi_wide[3] = {4.0 * PI, 4.0 * PI, 4.0 * PI};
    rng_state = 23;
    double worst_tip = 0.0, worst_q = 0.0;
    int fail_pos = 0, fail_phi = 0, n = 1000;
    for (int s = 0; s < n; s++) {
        double p[2], q[3], qd[3], qp[3];
        random_area_point(DP_KIN_AREA_MARGIN, p);
        CU_ASSERT_EQUAL(dp_kin_ik(&a, p, urange(-PI, PI), q), DP_KIN_OK);
        /* Position only, from the middle of the joint box: a different solution of the redundant arm,
           on the same (flexed) elbow branch, within the limits, reaching the same point. */
        if (dp_ref_kin_ik_dls(a.links, a.q_min, a.q_max, p, NULL, q_mid, qd) < 0) {
            fail_pos++;
        } else {
            double tq[2], td[2];
            dp_kin_fk(&a, q, tq);
            dp_kin_fk(&a, qd, td);
            worst_tip = fmax(worst_tip, hypot(tq[0] - td[0], tq[1] - td[1]));
            CU_ASSERT(dp_kin_within_limits(&a, qd) && dp_kin_within_limits(&a, q));
            CU_ASSERT(qd[1] > 0.0 && q[1] > 0.0);
        }
        /* With our hand angle as a third task the solution is unique: the joints must agree. */
        double phi = q[0] + q[1] + q[2];
        /* Our hand angle often puts a joint on its limit (1e-9 rad inside), where a box-projected
           reference can stall on the face: it runs unconstrained, and must land on the flexed branch. */
        int found = 0;
        for (int st = 0; st < 4 && !found; st++) {
            const double starts[4][3] = {
                {q_mid[0], q_mid[1], q_mid[2]}, {-0.5, 0.3, 0.0}, {-1.0, 1.5, 1.0}, {0.5, 1.0, -0.3}};
            found = dp_ref_kin_ik_dls(a.links, lo_wide, hi_wide, p, &phi, starts[st], qp) >= 0 && wrap(qp[1]) > 0.0;
        }
        if (!found) {
            fail_phi++;
        } else {
            for (int j = 0; j < 3; j++)
                worst_q = fmax(worst_q, fabs(wrap(qp[j] - q[j])));
        }
    }
    printf("\n    %d points: DLS failures %d (position) %d (with phi), tip diff %.2g m, joint diff %.2g rad", n,
           fail_pos, fail_phi, worst_tip, worst_q);
    CU_ASSERT(fail_pos <= n / 100);
    CU_ASSERT(fail_phi <= n / 100);
    CU_ASSERT(worst_tip <= 1e-9);
    CU_ASSERT(worst_q <= 1e-8);
}

/* Hand angles in [-pi, pi) on a 0.05 degree grid admissible at p, by the geometric reference. */
#define SCAN_N 7200
static int scan_admissible(const dp_kin_arm_t *a, const double p[2], unsigned char adm[SCAN_N])
{
    int arcs = 0;
    for (int t = 0; t < SCAN_N; t++) {
        double q[3];
        adm[t] = (unsigned char)dp_ref_kin_at_phi(a->links, a->q_min, a->q_max, p, -PI + 2.0 * PI * t / SCAN_N, 0.0, q);
    }
    for (int t = 0; t < SCAN_N; t++)
        if (adm[t] && !adm[(t + SCAN_N - 1) % SCAN_N])
            arcs++;
    return arcs;
}

static void test_phi_nearest(void)
{
    /* The chosen hand angle is admissible (reference check) and no scanned admissible angle is nearer phi_prev. */
    dp_kin_arm_t a;
    dp_kin_arm_default(&a);
    static unsigned char adm[SCAN_N];
    rng_state = 37;
    int kept = 0, moved = 0, worse = 0, not_adm = 0;
    for (int s = 0; s < 300; s++) {
        double p[2], q[3], qr[3];
        random_area_point(DP_KIN_AREA_MARGIN, p);
        double phi_prev = urange(-3.0 * PI, 3.0 * PI);
        CU_ASSERT_EQUAL_FATAL(dp_kin_ik(&a, p, phi_prev, q), DP_KIN_OK);
        double phi = q[0] + q[1] + q[2];
        if (!dp_ref_kin_at_phi(a.links, a.q_min, a.q_max, p, phi, 1e-7, qr))
            not_adm++;
        scan_admissible(&a, p, adm);
        double best = INFINITY;
        for (int t = 0; t < SCAN_N; t++)
            if (adm[t])
                best = fmin(best, fabs(wrap(-PI + 2.0 * PI * t / SCAN_N - phi_prev)));
        double mine = fabs(wrap(phi - phi_prev));
        if (mine > best + 1e-8)
            worse++;
        double qq[3];
        if (dp_ref_kin_at_phi(a.links, a.q_min, a.q_max, p, phi_prev, -1e-6, qq)) {
            kept++;
            CU_ASSERT(mine <= 1e-12);
        } else {
            moved++;
        }
    }
    printf("\n    phi_prev kept %d, moved to the admissible set %d", kept, moved);
    CU_ASSERT(kept > 20 && moved > 20);
    CU_ASSERT_EQUAL(not_adm, 0);
    CU_ASSERT_EQUAL(worse, 0);
}

static void test_single_interval(void)
{
    /* With the default limits the admissible hand angles form one interval at every point of the area
       grown by the margin: why "nearest to the previous" never has to jump. */
    dp_kin_arm_t a;
    dp_kin_arm_default(&a);
    static unsigned char adm[SCAN_N];
    int multi = 0, empty = 0;
    double narrowest = INFINITY;
    for (int i = 0; i <= 16; i++)
        for (int k = 0; k <= 31; k++) {
            double p[2] = {0.155 + 0.16 * i / 16.0, -0.155 + 0.31 * k / 31.0};
            int arcs = scan_admissible(&a, p, adm);
            int cnt = 0;
            for (int t = 0; t < SCAN_N; t++)
                cnt += adm[t];
            if (cnt == 0)
                empty++;
            else if (arcs > 1)
                multi++;
            narrowest = fmin(narrowest, cnt * 360.0 / SCAN_N);
        }
    printf("\n    narrowest admissible interval %.1f deg", narrowest);
    CU_ASSERT_EQUAL(empty, 0);
    CU_ASSERT_EQUAL(multi, 0);
    /* The same arm with a wrist bending 90 degrees outwards splits it (the reason for -30 degrees). */
    a.q_min[2] = -90.0 * DEG;
    multi = 0;
    for (int i = 0; i <= 16; i++)
        for (int k = 0; k <= 31; k++) {
            double p[2] = {0.155 + 0.16 * i / 16.0, -0.155 + 0.31 * k / 31.0};
            multi += scan_admissible(&a, p, adm) > 1;
        }
    CU_ASSERT(multi > 0);
}

static void test_limits_everywhere(void)
{
    /* Any finite target, reachable or not: finite joints within the limits. */
    dp_kin_arm_t a;
    dp_kin_arm_default(&a);
    rng_state = 41;
    int bad = 0, unreachable = 0;
    for (int s = 0; s < 20000; s++) {
        double p[2] = {urange(-0.6, 0.6), urange(-0.6, 0.6)}, q[3];
        if (s % 7 == 0)
            p[0] *= 1e-3, p[1] *= 1e-3; /* near the shoulder */
        dp_kin_status_t st = dp_kin_ik(&a, p, urange(-10.0, 10.0), q);
        if (st == DP_KIN_UNREACHABLE)
            unreachable++;
        if ((st != DP_KIN_OK && st != DP_KIN_UNREACHABLE) || !finite3(q) || !dp_kin_within_limits(&a, q))
            bad++;
        if (st == DP_KIN_OK && tip_error(&a, q, p) > 1e-9)
            bad++;
    }
    double origin_pt[2] = {0.0, 0.0}, q[3];
    CU_ASSERT_EQUAL(dp_kin_ik(&a, origin_pt, 0.0, q), DP_KIN_UNREACHABLE);
    CU_ASSERT(finite3(q) && dp_kin_within_limits(&a, q));
    CU_ASSERT_EQUAL(bad, 0);
    CU_ASSERT(unreachable > 1000);
}

static void test_unreachable_nearest(void)
{
    dp_kin_arm_t a;
    dp_kin_arm_default(&a);
    /* Straight out: the nearest point is at the full reach, elbow at its limit, wrist straight in line. */
    const double l1 = a.links[0], l2 = a.links[1];
    const double reach = sqrt(l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * cos(a.q_min[1])) + a.links[2];
    double far[2] = {0.5, 0.0}, q[3], t[2];
    CU_ASSERT_EQUAL(dp_kin_ik(&a, far, 0.0, q), DP_KIN_UNREACHABLE);
    dp_kin_fk(&a, q, t);
    CU_ASSERT_DOUBLE_EQUAL(hypot(t[0], t[1]), reach, 1e-12);
    CU_ASSERT_DOUBLE_EQUAL(t[1], 0.0, 1e-12);
    CU_ASSERT_DOUBLE_EQUAL(q[1], a.q_min[1], 1e-12);

    /* Elsewhere: no configuration of a 2-degree grid of the joint box comes nearer than ours. */
    const double targets[][2] = {{0.5, 0.3}, {-0.3, 0.05}, {0.0, -0.4}, {0.02, 0.01}, {-0.3, -0.3}, {0.1, 0.5}};
    const double step = 2.0 * DEG;
    int worse = 0;
    for (size_t n = 0; n < sizeof targets / sizeof targets[0]; n++) {
        CU_ASSERT_EQUAL(dp_kin_ik(&a, targets[n], 1.0, q), DP_KIN_UNREACHABLE);
        CU_ASSERT(dp_kin_within_limits(&a, q));
        double mine = tip_error(&a, q, targets[n]), best = INFINITY;
        for (double q0 = a.q_min[0]; q0 <= a.q_max[0]; q0 += step)
            for (double q1 = a.q_min[1]; q1 <= a.q_max[1]; q1 += step)
                for (double q2 = a.q_min[2]; q2 <= a.q_max[2]; q2 += step) {
                    double g[3] = {q0, q1, q2};
                    best = fmin(best, tip_error(&a, g, targets[n]));
                }
        if (mine > best + 1e-12)
            worse++;
        /* The grid is within a few mm of the true nearest point, so ours cannot be far better either. */
        CU_ASSERT(mine >= best - 0.01);
    }
    CU_ASSERT_EQUAL(worse, 0);
}

static void test_notfinite(void)
{
    dp_kin_arm_t a;
    dp_kin_arm_default(&a);
    const double bad[][2] = {{NAN, 0.2}, {0.2, INFINITY}, {-INFINITY, NAN}};
    for (int n = 0; n < 3; n++) {
        double q[3] = {1.0, 2.0, 3.0};
        CU_ASSERT_EQUAL(dp_kin_ik(&a, bad[n], 0.0, q), DP_KIN_NOTFINITE);
        CU_ASSERT(q[0] == 1.0 && q[1] == 2.0 && q[2] == 3.0);
    }
    double p[2] = {0.235, 0.0}, q[3] = {1.0, 2.0, 3.0};
    CU_ASSERT_EQUAL(dp_kin_ik(&a, p, NAN, q), DP_KIN_NOTFINITE);
    CU_ASSERT(q[0] == 1.0);
}

static void test_area_check(void)
{
    dp_kin_arm_t a;
    dp_kin_arm_default(&a);
    CU_ASSERT_EQUAL(dp_kin_check_area(&a, ORIGIN, SIZE, DP_KIN_AREA_MARGIN), DP_OK);
    /* The far corners lie 0.3444 m out; the reach is 0.3552 m: 12 mm of margin is too much. */
    CU_ASSERT_EQUAL(dp_kin_check_area(&a, ORIGIN, SIZE, 0.012), DP_E_RANGE);
    const double far[2] = {0.30, 0.0}, near[2] = {0.15, 0.0}, behind[2] = {-0.2, 0.0};
    CU_ASSERT_EQUAL(dp_kin_check_area(&a, far, SIZE, DP_KIN_AREA_MARGIN), DP_E_RANGE);
    CU_ASSERT_EQUAL(dp_kin_check_area(&a, near, SIZE, DP_KIN_AREA_MARGIN), DP_E_RANGE);
    CU_ASSERT_EQUAL(dp_kin_check_area(&a, behind, SIZE, 0.0), DP_E_RANGE);
    const double small[2] = {0.05, 0.05}, zero[2] = {0.0, 0.1}, nan_o[2] = {NAN, 0.0};
    CU_ASSERT_EQUAL(dp_kin_check_area(&a, far, small, DP_KIN_AREA_MARGIN), DP_OK);
    CU_ASSERT_EQUAL(dp_kin_check_area(&a, ORIGIN, zero, DP_KIN_AREA_MARGIN), DP_E_RANGE);
    CU_ASSERT_EQUAL(dp_kin_check_area(&a, ORIGIN, SIZE, -0.001), DP_E_RANGE);
    CU_ASSERT_EQUAL(dp_kin_check_area(&a, nan_o, SIZE, DP_KIN_AREA_MARGIN), DP_E_NOTFINITE);
    /* The limits matter too: a wrist that cannot bend inwards loses the near part of the area. */
    dp_kin_arm_t b = a;
    b.q_max[2] = 20.0 * DEG;
    CU_ASSERT_EQUAL(dp_kin_check_area(&b, ORIGIN, SIZE, DP_KIN_AREA_MARGIN), DP_E_RANGE);
}

static void home_pose(const dp_kin_arm_t *a, double q[3])
{
    CU_ASSERT_EQUAL_FATAL(dp_kin_ik(a, ORIGIN, 0.0, q), DP_KIN_OK);
}

/* The classic profile, written out independently: s = t / T. */
static double mj_pos(double s)
{
    return 10.0 * pow(s, 3) - 15.0 * pow(s, 4) + 6.0 * pow(s, 5);
}
static double mj_vel(double s, double T)
{
    return (30.0 * pow(s, 2) - 60.0 * pow(s, 3) + 30.0 * pow(s, 4)) / T;
}
static double mj_acc(double s, double T)
{
    return (60.0 * s - 180.0 * pow(s, 2) + 120.0 * pow(s, 3)) / (T * T);
}

/*
 * The check against the old one (every sample through dp_kin_ik at hand angle 0), on random arms
 * (lengths and limits within dp_kin_arm_check's ranges) and areas around and across their reach: the
 * same verdict every time, with both verdicts well represented.
 */
static void test_area_check_equivalence(void)
{
    rng_state = 0x11a5ea11u;
    int n = 0, ok = 0, differ = 0;
    while (n < 1200) {
        dp_kin_arm_t a;
        for (int i = 0; i < 3; i++)
            a.links[i] = urange(0.03, 0.25);
        a.q_min[0] = urange(-3.0, 0.5);
        a.q_max[0] = urange(a.q_min[0] + 0.2, 3.0);
        a.q_min[1] = urange(0.02, 1.5);
        a.q_max[1] = urange(a.q_min[1] + 0.1, 3.1);
        a.q_min[2] = urange(-3.0, 0.5);
        a.q_max[2] = urange(a.q_min[2] + 0.1, 3.0);
        if (a.q_max[0] >= PI || a.q_max[1] >= PI || a.q_max[2] >= PI || dp_kin_arm_check(&a) != DP_OK)
            continue;
        const double reach = a.links[0] + a.links[1] + a.links[2];
        /* Small areas (a few thousand samples each): every other one centred on a reachable tip, the
           others anywhere within 1.1 reaches of the shoulder. */
        double origin[2];
        if (n % 2) {
            const double q[3] = {urange(a.q_min[0], a.q_max[0]), urange(a.q_min[1], a.q_max[1]),
                                 urange(a.q_min[2], a.q_max[2])};
            dp_kin_fk(&a, q, origin);
        } else {
            double r = urange(0.0, 1.1) * reach, th = urange(-PI, PI);
            origin[0] = r * cos(th);
            origin[1] = r * sin(th);
        }
        const double size[2] = {urange(0.002, 0.06), urange(0.002, 0.06)};
        const double margin = urange(0.0, 0.01);
        dp_status_t mine = dp_kin_check_area(&a, origin, size, margin);
        dp_status_t ref = dp_ref_kin_check_area(&a, origin, size, margin);
        differ += mine != ref;
        ok += ref == DP_OK;
        ++n;
    }
    /* And the default arm on areas sliding across the edge of its reach, 3 mm apart. */
    dp_kin_arm_t d;
    dp_kin_arm_default(&d);
    int edge_ok = 0;
    for (int i = 0; i < 20; i++) {
        const double origin[2] = {0.20 + 0.003 * i, 0.0};
        dp_status_t mine = dp_kin_check_area(&d, origin, SIZE, DP_KIN_AREA_MARGIN);
        dp_status_t ref = dp_ref_kin_check_area(&d, origin, SIZE, DP_KIN_AREA_MARGIN);
        differ += mine != ref;
        edge_ok += ref == DP_OK;
    }
    printf("\n    %d random arms and areas: %d reachable, %d not; default arm across its edge: %d of 20 reachable; "
           "%d verdicts differ",
           n, ok, n - ok, edge_ok, differ);
    CU_ASSERT_EQUAL(differ, 0);
    CU_ASSERT(ok > n / 5 && n - ok > n / 5);
    CU_ASSERT(edge_ok > 0 && edge_ok < 20);
}

static void test_mjc_profile(void)
{
    dp_kin_arm_t a;
    dp_kin_arm_default(&a);
    double q0[3];
    home_pose(&a, q0);
    dp_mjc_t c;
    const double T = 0.5, dt = 0.025; /* 20 steps, the middle at the 10th */
    CU_ASSERT_EQUAL_FATAL(dp_mjc_init(&c, &a, ORIGIN, SIZE, T, q0), DP_OK);
    const double target[2] = {0.06, -0.12};
    CU_ASSERT_EQUAL(dp_mjc_set_target(&c, target), DP_KIN_OK);
    dp_mjc_out_t o;
    double prev_q[3] = {q0[0], q0[1], q0[2]}, worst_fk = 0.0, worst_prof = 0.0, worst_rate = 0.0;
    for (int k = 1; k <= 20; k++) {
        dp_mjc_step(&c, dt, &o);
        double s = k * dt / T;
        for (int i = 0; i < 2; i++) {
            worst_prof = fmax(worst_prof, fabs(o.pos[i] - target[i] * mj_pos(s)));
            worst_prof = fmax(worst_prof, fabs(o.vel[i] - target[i] * mj_vel(s, T)));
            worst_prof = fmax(worst_prof, fabs(o.acc[i] - target[i] * mj_acc(s, T)) * 1e-2);
        }
        double p[2];
        dp_kin_ws_to_shoulder(ORIGIN, o.pos, p);
        worst_fk = fmax(worst_fk, tip_error(&a, o.q_ref, p));
        CU_ASSERT_EQUAL(o.ik, DP_KIN_OK);
        /* qdot_ref is the step's mean joint rate: J at the middle of the step maps it to the mean tip velocity. */
        double qm[3], J[2][3], p_prev[2];
        for (int j = 0; j < 3; j++)
            qm[j] = 0.5 * (o.q_ref[j] + prev_q[j]);
        dp_kin_jacobian(&a, qm, J);
        dp_kin_fk(&a, prev_q, p_prev);
        for (int r = 0; r < 2; r++) {
            double v = J[r][0] * o.qdot_ref[0] + J[r][1] * o.qdot_ref[1] + J[r][2] * o.qdot_ref[2];
            worst_rate = fmax(worst_rate, fabs(v - (p[r] - p_prev[r]) / dt));
        }
        for (int j = 0; j < 3; j++)
            prev_q[j] = o.q_ref[j];
        if (k == 1) { /* start: from rest, a third-order rise: s = 0.05 gives 0.001158125 of the way */
            CU_ASSERT_DOUBLE_EQUAL(o.pos[0], 0.001158125 * target[0], 1e-15);
            CU_ASSERT_DOUBLE_EQUAL(o.vel[1], 0.0676875 * target[1] / T, 1e-14);
        }
        if (k == 10) { /* middle: halfway, peak speed 15/8 D/T, no acceleration */
            CU_ASSERT_DOUBLE_EQUAL(o.pos[0], 0.5 * target[0], 1e-12);
            CU_ASSERT_DOUBLE_EQUAL(o.pos[1], 0.5 * target[1], 1e-12);
            CU_ASSERT_DOUBLE_EQUAL(o.vel[0], 1.875 * target[0] / T, 1e-12);
            CU_ASSERT_DOUBLE_EQUAL(o.acc[1], 0.0, 1e-9);
            CU_ASSERT(o.moving);
        }
    }
    /* end: on the target exactly, at rest */
    CU_ASSERT(o.pos[0] == target[0] && o.pos[1] == target[1]);
    CU_ASSERT(o.vel[0] == 0.0 && o.vel[1] == 0.0 && o.acc[0] == 0.0 && o.acc[1] == 0.0);
    CU_ASSERT(!o.moving);
    dp_mjc_step(&c, dt, &o);
    CU_ASSERT(o.qdot_ref[0] == 0.0 && o.qdot_ref[1] == 0.0 && o.qdot_ref[2] == 0.0);
    CU_ASSERT(o.pos[0] == target[0] && o.pos[1] == target[1]);
    CU_ASSERT(worst_prof < 1e-10);
    CU_ASSERT(worst_fk < 1e-12);
    CU_ASSERT(worst_rate < 0.05); /* m/s; O(dt^2) curvature of the map, against peaks of 0.5 m/s */
    printf("\n    profile error %.2g, references' tip error %.2g m, J qdot vs mean velocity %.2g m/s", worst_prof,
           worst_fk, worst_rate);

    /* At 50 Hz a move of 0.5 s ends on its 25th step despite the rounding of 25 x 0.02. */
    CU_ASSERT_EQUAL(dp_mjc_set_target(&c, (const double[2]){0.0, 0.0}), DP_KIN_OK);
    for (int k = 1; k <= 25; k++) {
        dp_mjc_step(&c, 0.02, &o);
        CU_ASSERT(o.moving == (k < 25));
    }
    CU_ASSERT(o.pos[0] == 0.0 && o.pos[1] == 0.0);
}

static void test_mjc_targets(void)
{
    dp_kin_arm_t a;
    dp_kin_arm_default(&a);
    double q0[3];
    home_pose(&a, q0);
    dp_mjc_t c;
    CU_ASSERT_EQUAL_FATAL(dp_mjc_init(&c, &a, ORIGIN, SIZE, 0.5, q0), DP_OK);
    dp_mjc_out_t o;
    /* Outside the area: clipped onto its edge (here the far left corner), flagged. */
    CU_ASSERT_EQUAL(dp_mjc_set_target(&c, (const double[2]){0.4, 0.2}), DP_KIN_CLIPPED);
    for (int k = 0; k < 30; k++)
        dp_mjc_step(&c, 0.02, &o);
    CU_ASSERT(o.pos[0] == 0.075 && o.pos[1] == 0.15);
    CU_ASSERT_EQUAL(o.ik, DP_KIN_OK);
    CU_ASSERT_EQUAL(dp_mjc_set_target(&c, (const double[2]){-1.0, 0.05}), DP_KIN_CLIPPED);
    for (int k = 0; k < 30; k++)
        dp_mjc_step(&c, 0.02, &o);
    CU_ASSERT(o.pos[0] == -0.075 && o.pos[1] == 0.05);
    CU_ASSERT_EQUAL(dp_mjc_set_target(&c, (const double[2]){0.075, -0.15}), DP_KIN_OK); /* on the edge */

    /* Not finite: ignored, the running path goes on to its target. */
    for (int k = 0; k < 10; k++)
        dp_mjc_step(&c, 0.02, &o);
    double before[2] = {o.pos[0], o.pos[1]};
    CU_ASSERT_EQUAL(dp_mjc_set_target(&c, (const double[2]){NAN, 0.0}), DP_KIN_NOTFINITE);
    CU_ASSERT_EQUAL(dp_mjc_set_target(&c, (const double[2]){0.0, -INFINITY}), DP_KIN_NOTFINITE);
    dp_mjc_step(&c, 0.02, &o);
    CU_ASSERT(hypot(o.pos[0] - before[0], o.pos[1] - before[1]) < 0.02);
    for (int k = 0; k < 30; k++)
        dp_mjc_step(&c, 0.02, &o);
    CU_ASSERT(o.pos[0] == 0.075 && o.pos[1] == -0.15);
    CU_ASSERT(finite3(o.q_ref) && finite3(o.qdot_ref));

    /* A new target mid-path: starts from the current path point, at rest, so the point does not jump. */
    CU_ASSERT_EQUAL(dp_mjc_set_target(&c, (const double[2]){-0.07, 0.14}), DP_KIN_OK);
    for (int k = 0; k < 12; k++)
        dp_mjc_step(&c, 0.02, &o);
    double mid[2] = {o.pos[0], o.pos[1]};
    CU_ASSERT_EQUAL(dp_mjc_set_target(&c, (const double[2]){0.07, 0.14}), DP_KIN_OK);
    dp_mjc_step(&c, 0.02, &o);
    double d = 0.07 - mid[0];
    CU_ASSERT(fabs(o.pos[0] - (mid[0] + d * mj_pos(0.04))) < 1e-12);
    CU_ASSERT(fabs(o.vel[0] - d * mj_vel(0.04, 0.5)) < 1e-12);

    /* Bad configurations. */
    const double bad_q[3] = {0.0, 0.0, 0.0}; /* elbow straight: outside its limits */
    CU_ASSERT_EQUAL(dp_mjc_init(&c, &a, ORIGIN, SIZE, 0.5, bad_q), DP_E_RANGE);
    CU_ASSERT_EQUAL(dp_mjc_init(&c, &a, ORIGIN, SIZE, 0.0, q0), DP_E_RANGE);
    CU_ASSERT_EQUAL(dp_mjc_init(&c, &a, ORIGIN, (const double[2]){0.15, -0.3}, 0.5, q0), DP_E_RANGE);
    CU_ASSERT_EQUAL(dp_mjc_init(&c, &a, (const double[2]){NAN, 0.0}, SIZE, 0.5, q0), DP_E_NOTFINITE);
    dp_kin_arm_t b = a;
    b.q_min[1] = -1.0;
    CU_ASSERT_EQUAL(dp_mjc_init(&c, &b, ORIGIN, SIZE, 0.5, q0), DP_E_RANGE);
}

/* A controller restarted for each path with a move time that sets its peak speed; the arm's pose carries over. */
typedef struct {
    dp_kin_arm_t arm;
    double q[3];   /* last joint references, rad */
    double pos[2]; /* last path point, workspace coordinates, m */
} walker_t;

static void walker_init(walker_t *w)
{
    dp_kin_arm_default(&w->arm);
    home_pose(&w->arm, w->q);
    w->pos[0] = w->pos[1] = 0.0;
}

/* Runs the controller at 50 Hz along a straight path to target (workspace, m) with peak speed at most
   speed (m/s) and move time at least 0.5 s; returns the worst joint step, rad. */
static double run_path(walker_t *w, const double target[2], double speed, int *bad)
{
    const double dt = 0.02;
    double len = hypot(target[0] - w->pos[0], target[1] - w->pos[1]);
    dp_mjc_t c;
    /* Peak speed of the profile: 15/8 len / T. */
    if (dp_mjc_init(&c, &w->arm, ORIGIN, SIZE, fmax(0.5, 1.875 * len / speed), w->q) != DP_OK ||
        dp_mjc_set_target(&c, target) != DP_KIN_OK)
        (*bad)++;
    double worst = 0.0;
    dp_mjc_out_t o;
    do {
        dp_mjc_step(&c, dt, &o);
        if (o.ik != DP_KIN_OK || !finite3(o.q_ref) || !finite3(o.qdot_ref))
            (*bad)++;
        for (int j = 0; j < 3; j++) {
            worst = fmax(worst, fabs(o.q_ref[j] - w->q[j]));
            w->q[j] = o.q_ref[j];
        }
    } while (o.moving);
    w->pos[0] = o.pos[0];
    w->pos[1] = o.pos[1];
    return worst;
}

static void test_continuity(void)
{
    /* Straight paths between every pair of the corners, edge midpoints and centre, then random ones, at
       5 mm/s peak so that at 50 Hz the tip moves <= 0.1 mm per iteration: no joint step above 1 degree. */
    walker_t w;
    walker_init(&w);
    const dp_kin_arm_t a = w.arm;
    double q0[3] = {w.q[0], w.q[1], w.q[2]};
    double pts[9][2];
    int n = 0, bad = 0;
    for (int i = -1; i <= 1; i++)
        for (int k = -1; k <= 1; k++) {
            pts[n][0] = 0.5 * SIZE[0] * i;
            pts[n][1] = 0.5 * SIZE[1] * k;
            n++;
        }
    double worst = 0.0;
    for (int i = 0; i < n; i++)
        for (int k = 0; k < n; k++)
            if (i != k) {
                run_path(&w, pts[i], 0.005, &bad);
                worst = fmax(worst, run_path(&w, pts[k], 0.005, &bad));
            }
    rng_state = 53;
    for (int s = 0; s < 40; s++) {
        double p[2] = {urange(-0.075, 0.075), urange(-0.15, 0.15)};
        worst = fmax(worst, run_path(&w, p, 0.005, &bad));
    }
    printf("\n    worst joint step at 5 mm/s: %.3f deg", worst / DEG);
    CU_ASSERT_EQUAL(bad, 0);
    CU_ASSERT(worst <= 1.0 * DEG);

    /* Finer: along the same kind of paths at 10 um steps a jump would stay large; smooth motion scales
       down. The elbow near 5.5 degrees is the steepest smooth part, ~140 rad/m. */
    double phi = q0[0] + q0[1] + q0[2], q[3], qp[3] = {q0[0], q0[1], q0[2]}, ratio = 0.0;
    const double from[2] = {ORIGIN[0], ORIGIN[1]};
    double cur[2] = {from[0], from[1]};
    for (int i = 0; i < n; i++) {
        double to[2];
        dp_kin_ws_to_shoulder(ORIGIN, pts[(i * 4) % n], to);
        double len = hypot(to[0] - cur[0], to[1] - cur[1]);
        long m = (long)ceil(len / 1e-5);
        for (long k = 1; k <= m; k++) {
            double s = (double)k / (double)m, p[2] = {cur[0] + s * (to[0] - cur[0]), cur[1] + s * (to[1] - cur[1])};
            if (dp_kin_ik(&a, p, phi, q) != DP_KIN_OK)
                bad++;
            for (int j = 0; j < 3; j++) {
                ratio = fmax(ratio, fabs(q[j] - qp[j]) / (len / (double)m));
                qp[j] = q[j];
            }
            phi = q[0] + q[1] + q[2];
        }
        cur[0] = to[0];
        cur[1] = to[1];
    }
    printf(", worst joint rate %.0f rad/m", ratio);
    CU_ASSERT_EQUAL(bad, 0);
    CU_ASSERT(ratio < 300.0);
}

static void test_default_speed(void)
{
    /* Information for the arm's servo: joint steps along 0.5 s moves between corners at 50 Hz. */
    walker_t w;
    walker_init(&w);
    const double corners[4][2] = {{0.075, 0.15}, {-0.075, -0.15}, {0.075, -0.15}, {-0.075, 0.15}};
    double worst = 0.0;
    int bad = 0;
    for (int r = 0; r < 3; r++)
        for (int i = 0; i < 4; i++) {
            worst = fmax(worst, run_path(&w, corners[i], 1e9, &bad));
            worst = fmax(worst, run_path(&w, (const double[2]){0.0, 0.0}, 1e9, &bad));
        }
    printf("\n    worst joint step, 0.5 s moves through the corners: %.2f deg", worst / DEG);
    CU_ASSERT_EQUAL(bad, 0);
    CU_ASSERT(worst < 30.0 * DEG);
}

/* smooth retargeting: from rest the same bits as rest-to-rest; mid-path the velocity carries over, and the new
   path ends on the target at rest after move_time. */
static void test_mjc_smooth_retarget(void)
{
    dp_kin_arm_t a;
    dp_kin_arm_default(&a);
    double q0[3];
    home_pose(&a, q0);
    const double T = 0.5, dt = 0.02, A[2] = {0.05, -0.10}, B[2] = {-0.04, 0.03};
    dp_mjc_t rest, smooth;
    CU_ASSERT_EQUAL_FATAL(dp_mjc_init(&rest, &a, ORIGIN, SIZE, T, q0), DP_OK);
    CU_ASSERT_EQUAL_FATAL(dp_mjc_init(&smooth, &a, ORIGIN, SIZE, T, q0), DP_OK);
    dp_mjc_set_smooth(&smooth, true);
    CU_ASSERT_EQUAL(dp_mjc_set_target(&rest, A), DP_KIN_OK);
    CU_ASSERT_EQUAL(dp_mjc_set_target(&smooth, A), DP_KIN_OK);
    dp_mjc_out_t o1, o2;
    int same = 1;
    for (int k = 0; k < 10; k++) {
        dp_mjc_step(&rest, dt, &o1);
        dp_mjc_step(&smooth, dt, &o2);
        same &= memcmp(o1.pos, o2.pos, sizeof o1.pos) == 0 && memcmp(o1.q_ref, o2.q_ref, sizeof o1.q_ref) == 0;
    }
    CU_ASSERT(same);
    const double v_before[2] = {o2.vel[0], o2.vel[1]}, a_before[2] = {o2.acc[0], o2.acc[1]};
    CU_ASSERT(hypot(v_before[0], v_before[1]) > 0.1); /* mid-path: well under way */
    CU_ASSERT_EQUAL(dp_mjc_set_target(&rest, B), DP_KIN_OK);
    CU_ASSERT_EQUAL(dp_mjc_set_target(&smooth, B), DP_KIN_OK);
    dp_mjc_step(&rest, dt, &o1);
    dp_mjc_step(&smooth, dt, &o2);
    for (int i = 0; i < 2; i++) {
        /* one step on: v0 + a0 dt up to the jerk term, against a rest start of at most 30 h dt^2 / T^3 */
        CU_ASSERT(fabs(o2.vel[i] - (v_before[i] + a_before[i] * dt)) < 0.05);
        CU_ASSERT(fabs(o1.vel[i]) < 0.02);
    }
    for (int k = 1; k < 25; k++) {
        dp_mjc_step(&smooth, dt, &o2);
        CU_ASSERT_EQUAL(o2.moving, k < 24);
    }
    CU_ASSERT(o2.pos[0] == B[0] && o2.pos[1] == B[1]);
    CU_ASSERT(o2.vel[0] == 0.0 && o2.vel[1] == 0.0);
}

int main(void)
{
    CU_initialize_registry();
    CU_pSuite s = CU_add_suite("icub_kin", NULL, NULL);
    CU_add_test(s, "arm defaults and check", test_arm_check);
    CU_add_test(s, "FK and Jacobian", test_fk_jacobian);
    CU_add_test(s, "FK(IK) on a 1 mm grid of the area", test_roundtrip_grid);
    CU_add_test(s, "IK against damped least squares (Eigen)", test_against_dls);
    CU_add_test(s, "hand angle nearest the previous one", test_phi_nearest);
    CU_add_test(s, "one admissible interval over the area", test_single_interval);
    CU_add_test(s, "joint limits for any target", test_limits_everywhere);
    CU_add_test(s, "unreachable: nearest reachable point", test_unreachable_nearest);
    CU_add_test(s, "NaN and infinite inputs", test_notfinite);
    CU_add_test(s, "working-area check", test_area_check);
    CU_add_test(s, "working-area check: same verdicts as every sample through dp_kin_ik", test_area_check_equivalence);
    CU_add_test(s, "min-jerk profile", test_mjc_profile);
    CU_add_test(s, "controller targets: clip, NaN, retarget, config", test_mjc_targets);
    CU_add_test(s, "joint references continuous along paths", test_continuity);
    CU_add_test(s, "joint steps at the default move time", test_default_speed);
    CU_add_test(s, "smooth retargeting", test_mjc_smooth_retarget);
    return dp_cu_run();
}
