/* Planar 3R iCub arm: forward kinematics, Jacobian, closed-form IK over the hand angle, nearest reachable point, area
 * check. */
#include "dacpaint/icub_kin.h"

#include <math.h>
#include <stddef.h>

#include "dacpaint/assert.h"

#define KIN_PI 3.14159265358979323846
#define KIN_TWO_PI 6.28318530717958647692
#define KIN_DEG (KIN_PI / 180.0)
/* rad: how far inside an admissible arc the hand angle is put when it sits on the arc's end, so that the
   joint at its limit stays inside it despite rounding (far below any physical resolution). */
#define KIN_ARC_NUDGE 1e-9
/* Up to two hand angles per joint limit. */
#define KIN_MAX_CAND 12

void dp_kin_arm_default(dp_kin_arm_t *out)
{
    dp_kin_arm_t a;
    a.links[0] = DP_KIN_L1;
    a.links[1] = DP_KIN_L2;
    a.links[2] = DP_KIN_L3;
    a.q_min[0] = DP_KIN_SHOULDER_MIN_DEG * KIN_DEG;
    a.q_max[0] = DP_KIN_SHOULDER_MAX_DEG * KIN_DEG;
    a.q_min[1] = DP_KIN_ELBOW_MIN_DEG * KIN_DEG;
    a.q_max[1] = DP_KIN_ELBOW_MAX_DEG * KIN_DEG;
    a.q_min[2] = DP_KIN_WRIST_MIN_DEG * KIN_DEG;
    a.q_max[2] = DP_KIN_WRIST_MAX_DEG * KIN_DEG;
    *out = a;
}

dp_status_t dp_kin_arm_check(const dp_kin_arm_t *arm)
{
    DP_ASSERT(arm != NULL);
    for (int i = 0; i < 3; i++) {
        if (!isfinite(arm->links[i]) || !isfinite(arm->q_min[i]) || !isfinite(arm->q_max[i]))
            return DP_E_NOTFINITE;
        if (!(arm->links[i] > 0.0 && arm->links[i] <= 1.0) || !(arm->q_min[i] < arm->q_max[i]))
            return DP_E_RANGE;
    }
    /* The elbow strictly inside (0, pi): one branch, and links 1-2 never collinear, so the Jacobian has
       full rank inside the joint box (the reachable set's boundary then comes from the box's faces). */
    if (!(arm->q_min[1] > 0.0 && arm->q_max[1] < KIN_PI))
        return DP_E_RANGE;
    /* Shoulder and wrist strictly inside (-pi, pi): the wrap point of the angles lies outside the range. */
    if (!(arm->q_min[0] > -KIN_PI && arm->q_max[0] < KIN_PI && arm->q_min[2] > -KIN_PI && arm->q_max[2] < KIN_PI))
        return DP_E_RANGE;
    return DP_OK;
}

bool dp_kin_within_limits(const dp_kin_arm_t *arm, const double q[3])
{
    for (int i = 0; i < 3; i++)
        if (!(q[i] >= arm->q_min[i] && q[i] <= arm->q_max[i]))
            return false;
    return true;
}

void dp_kin_fk(const dp_kin_arm_t *arm, const double q[3], double tip[2])
{
    double a = 0.0, x = 0.0, y = 0.0;
    for (int i = 0; i < 3; i++) {
        a += q[i];
        x += arm->links[i] * cos(a);
        y += arm->links[i] * sin(a);
    }
    tip[0] = x;
    tip[1] = y;
}

void dp_kin_jacobian(const dp_kin_arm_t *arm, const double q[3], double jac[2][3])
{
    double a = 0.0, sx[3], sy[3];
    for (int i = 0; i < 3; i++) {
        a += q[i];
        sx[i] = arm->links[i] * cos(a);
        sy[i] = arm->links[i] * sin(a);
    }
    /* Joint j turns links j..2: the tip moves perpendicular to the vector from joint j to the tip. */
    double rx = 0.0, ry = 0.0;
    for (int j = 2; j >= 0; j--) {
        rx += sx[j];
        ry += sy[j];
        jac[0][j] = -ry;
        jac[1][j] = rx;
    }
}

void dp_kin_ws_to_shoulder(const double origin[2], const double ws[2], double shoulder[2])
{
    shoulder[0] = origin[0] + ws[0];
    shoulder[1] = origin[1] + ws[1];
}

void dp_kin_shoulder_to_ws(const double origin[2], const double shoulder[2], double ws[2])
{
    ws[0] = shoulder[0] - origin[0];
    ws[1] = shoulder[1] - origin[1];
}

/* To (-pi, pi]; angles already there are returned unchanged (no rounding added). */
static double wrap_pi(double a)
{
    if (a > KIN_PI || a <= -KIN_PI) {
        a = fmod(a, KIN_TWO_PI);
        if (a > KIN_PI)
            a -= KIN_TWO_PI;
        else if (a <= -KIN_PI)
            a += KIN_TWO_PI;
    }
    return a;
}

/* To [0, 2 pi). */
static double wrap_2pi(double a)
{
    a = fmod(a, KIN_TWO_PI);
    if (a < 0.0)
        a += KIN_TWO_PI;
    if (a >= KIN_TWO_PI)
        a = 0.0;
    return a;
}

static double clamp1(double c)
{
    return c > 1.0 ? 1.0 : (c < -1.0 ? -1.0 : c);
}

/*
 * The configuration reaching p with hand angle phi on the elbow's branch (elbow = acos of the law of
 * cosines, in [0, pi]). Returns whether it is admissible: wrist point within the elbow's reach and
 * every joint within its limits. q is filled in either case.
 */
static bool config_at(const dp_kin_arm_t *arm, const double p[2], double phi, double q[3])
{
    const double l1 = arm->links[0], l2 = arm->links[1], l3 = arm->links[2];
    double wx = p[0] - l3 * cos(phi);
    double wy = p[1] - l3 * sin(phi);
    double c2 = (wx * wx + wy * wy - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
    q[1] = acos(clamp1(c2));
    q[0] = wrap_pi(atan2(wy, wx) - atan2(l2 * sin(q[1]), l1 + l2 * cos(q[1])));
    q[2] = wrap_pi(phi - q[0] - q[1]);
    if (!(c2 >= -1.0 && c2 <= 1.0))
        return false;
    return dp_kin_within_limits(arm, q);
}

/*
 * The hand angles at which some joint of the IK solution for p sits on one of its limits: each limit
 * fixes one joint, and the remaining 2-link problem has at most two solutions. Between two consecutive
 * such angles no joint crosses a limit, so admissibility is constant there.
 */
static int limit_angles(const dp_kin_arm_t *arm, const double p[2], double cand[KIN_MAX_CAND])
{
    const double l1 = arm->links[0], l2 = arm->links[1], l3 = arm->links[2];
    const double d2 = p[0] * p[0] + p[1] * p[1];
    const double d = sqrt(d2);
    const double alpha = atan2(p[1], p[0]);
    int n = 0;
    for (int b = 0; b < 2; b++) {
        /* Elbow at a limit: links 1-2 are one rigid link of length re from the shoulder to the wrist. */
        double e = b ? arm->q_max[1] : arm->q_min[1];
        double re2 = l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * cos(e);
        double k = d > 0.0 ? (d2 + l3 * l3 - re2) / (2.0 * d * l3) : 2.0;
        if (k >= -1.0 && k <= 1.0) {
            double beta = acos(k);
            cand[n++] = alpha + beta;
            cand[n++] = alpha - beta;
        }
        /* Shoulder at a limit: the tip in the upper arm's frame, relative to the elbow, by links 2-3. */
        double c = b ? arm->q_max[0] : arm->q_min[0];
        double px = cos(c) * p[0] + sin(c) * p[1] - l1;
        double py = -sin(c) * p[0] + cos(c) * p[1];
        k = (px * px + py * py - l2 * l2 - l3 * l3) / (2.0 * l2 * l3);
        if (k >= -1.0 && k <= 1.0) {
            double q3 = acos(k);
            for (int s = 0; s < 2; s++) {
                double q3s = s ? -q3 : q3;
                double q2 = atan2(py, px) - atan2(l3 * sin(q3s), l2 + l3 * cos(q3s));
                cand[n++] = c + q2 + q3s;
            }
        }
        /* Wrist at a limit: links 2-3 are one rigid link of length lv at angle dv to the forearm. */
        c = b ? arm->q_max[2] : arm->q_min[2];
        double lv = sqrt(l2 * l2 + l3 * l3 + 2.0 * l2 * l3 * cos(c));
        double dv = atan2(l3 * sin(c), l2 + l3 * cos(c));
        k = (d2 - l1 * l1 - lv * lv) / (2.0 * l1 * lv);
        if (k >= -1.0 && k <= 1.0) {
            double th = acos(k);
            for (int s = 0; s < 2; s++) {
                double ths = s ? -th : th;
                double q1 = alpha - atan2(lv * sin(ths), l1 + lv * cos(ths));
                cand[n++] = q1 + (ths - dv) + c;
            }
        }
    }
    return n;
}

/* Configuration with joint j free in its range and the other two as given in q, whose tip is nearest p. */
static double nearest_on_arc(const dp_kin_arm_t *arm, const double p[2], int j, double q[3])
{
    /* Joint j's position: turning it moves the tip on a circle around it. */
    double cx = 0.0, cy = 0.0, a = 0.0;
    for (int i = 0; i < j; i++) {
        a += q[i];
        cx += arm->links[i] * cos(a);
        cy += arm->links[i] * sin(a);
    }
    double tip[2];
    q[j] = arm->q_min[j];
    dp_kin_fk(arm, q, tip);
    double a0 = atan2(tip[1] - cy, tip[0] - cx);
    double t = wrap_2pi(atan2(p[1] - cy, p[0] - cx) - a0);
    double span = arm->q_max[j] - arm->q_min[j];
    if (t <= span)
        q[j] = arm->q_min[j] + t;
    else if (t - span < KIN_TWO_PI - t)
        q[j] = arm->q_max[j];
    dp_kin_fk(arm, q, tip);
    return hypot(tip[0] - p[0], tip[1] - p[1]);
}

static void consider_arc(const dp_kin_arm_t *arm, const double p[2], int j, const double q_in[3], double *best,
                         double q_best[3])
{
    double q[3] = {q_in[0], q_in[1], q_in[2]};
    double dist = nearest_on_arc(arm, p, j, q);
    if (dist < *best) {
        *best = dist;
        for (int i = 0; i < 3; i++)
            q_best[i] = q[i];
    }
}

static bool in_range(const dp_kin_arm_t *arm, int j, double v)
{
    return v >= arm->q_min[j] && v <= arm->q_max[j];
}

/*
 * The reachable set is the image of the joint box. Inside the box the Jacobian has full rank (the elbow
 * never straightens), and on a face it keeps full rank except where the two free links of the face line
 * up; so the set's boundary lies on circle arcs with two joints fixed (at limits, or one at a limit and
 * one at such a singular value) and the third free. The nearest reachable point is the nearest point of
 * those arcs.
 */
static void nearest_reachable(const dp_kin_arm_t *arm, const double p[2], double q_out[3])
{
    const double l1 = arm->links[0], l2 = arm->links[1], l3 = arm->links[2];
    double best = INFINITY;
    double q[3];
    for (int j = 0; j < 3; j++) {
        int u = (j + 1) % 3, v = (j + 2) % 3;
        for (int bu = 0; bu < 2; bu++)
            for (int bv = 0; bv < 2; bv++) {
                q[j] = 0.0;
                q[u] = bu ? arm->q_max[u] : arm->q_min[u];
                q[v] = bv ? arm->q_max[v] : arm->q_min[v];
                consider_arc(arm, p, j, q, &best, q_out);
            }
    }
    for (int b = 0; b < 2; b++) {
        /* Shoulder at a limit: links 2 and 3 in line (wrist 0 or pi), elbow free. */
        q[0] = b ? arm->q_max[0] : arm->q_min[0];
        for (int s = 0; s < 2; s++) {
            q[2] = s ? KIN_PI : 0.0;
            if (in_range(arm, 2, q[2]))
                consider_arc(arm, p, 1, q, &best, q_out);
        }
        /* Elbow at a limit: shoulder, wrist point and tip in line, shoulder free. */
        q[0] = 0.0;
        q[1] = b ? arm->q_max[1] : arm->q_min[1];
        double wa = atan2(l2 * sin(q[1]), l1 + l2 * cos(q[1]));
        for (int s = 0; s < 2; s++) {
            q[2] = wrap_pi(wa - q[1] + (s ? KIN_PI : 0.0));
            if (in_range(arm, 2, q[2]))
                consider_arc(arm, p, 0, q, &best, q_out);
        }
        /* Wrist at a limit: shoulder, elbow and tip in line, shoulder free. */
        q[2] = b ? arm->q_max[2] : arm->q_min[2];
        double dv = atan2(l3 * sin(q[2]), l2 + l3 * cos(q[2]));
        for (int s = 0; s < 2; s++) {
            q[1] = wrap_pi(-dv + (s ? KIN_PI : 0.0));
            if (in_range(arm, 1, q[1]))
                consider_arc(arm, p, 0, q, &best, q_out);
        }
    }
}

/* The admissible arc of hand angles nearest to a given angle, as nearest_arc finds it. */
typedef struct {
    double dist;     /* rad from the given angle to the arc (0 inside) */
    double end, dir; /* its end nearest to the given angle; dir > 0: the arc starts there */
    double len, mid; /* its length and middle, rad */
} kin_arc_t;

/*
 * The limit angles of p cut the circle of hand angles into arcs on each of which admissibility is
 * constant (limit_angles): an arc is admissible when its middle is. Finds the admissible arc nearest to
 * f (rad, in [0, 2 pi)); false when there is none (then p is reachable at no hand angle that is not a
 * limit angle, and at every or no angle when there are no limit angles at all).
 */
static bool nearest_arc(const dp_kin_arm_t *arm, const double p[2], double f, kin_arc_t *best)
{
    double cand[KIN_MAX_CAND], q[3];
    int n = limit_angles(arm, p, cand);
    for (int i = 0; i < n; i++)
        cand[i] = wrap_2pi(cand[i]);
    for (int i = 1; i < n; i++) {
        double v = cand[i];
        int k = i;
        for (; k > 0 && cand[k - 1] > v; k--)
            cand[k] = cand[k - 1];
        cand[k] = v;
    }

    /* Arcs [cand[i], cand[i+1]] (the last one wraps round): the admissible one nearest to f, and
       its end nearest to f (end = a + len when dir < 0, a when dir > 0). */
    best->dist = INFINITY;
    for (int i = 0; i < n; i++) {
        double a = cand[i];
        double len = (i + 1 < n ? cand[i + 1] : cand[0] + KIN_TWO_PI) - a;
        double mid = a + 0.5 * len;
        if (!config_at(arm, p, mid, q))
            continue;
        double t = wrap_2pi(f - a);
        double dist, dir;
        if (t <= len) {
            /* f inside an admissible arc yet not admissible: within rounding of an end. */
            dist = 0.0;
            dir = t < len - t ? 1.0 : -1.0;
        } else if (t - len < KIN_TWO_PI - t) {
            dist = t - len;
            dir = -1.0;
        } else {
            dist = KIN_TWO_PI - t;
            dir = 1.0;
        }
        if (dist < best->dist) {
            best->dist = dist;
            best->dir = dir;
            best->end = dir > 0.0 ? a : a + len;
            best->len = len;
            best->mid = mid;
        }
    }
    return best->dist < INFINITY;
}

dp_kin_status_t dp_kin_ik(const dp_kin_arm_t *arm, const double target[2], double phi_prev, double q_out[3])
{
    DP_ASSERT(arm != NULL && target != NULL && q_out != NULL);
    if (!isfinite(target[0]) || !isfinite(target[1]) || !isfinite(phi_prev))
        return DP_KIN_NOTFINITE;
    double q[3];
    if (config_at(arm, target, phi_prev, q)) {
        for (int i = 0; i < 3; i++)
            q_out[i] = q[i];
        return DP_KIN_OK;
    }
    const double f = wrap_2pi(phi_prev);
    kin_arc_t best;
    if (nearest_arc(arm, target, f, &best)) {
        /* Just inside the end; further in only where a joint leaves its limit slowly and rounding keeps
           it outside, so that the result stays a continuous function of the target. The hand angle is
           kept continuous with phi_prev rather than wrapped. */
        bool ok = false;
        for (double nudge = KIN_ARC_NUDGE; !ok && nudge < 0.5 * best.len; nudge *= 100.0)
            ok = config_at(arm, target, phi_prev + wrap_pi(best.end + best.dir * nudge - f), q);
        if (!ok)
            config_at(arm, target, phi_prev + wrap_pi(best.mid - f), q);
        for (int i = 0; i < 3; i++)
            q_out[i] = q[i];
        return DP_KIN_OK;
    }
    nearest_reachable(arm, target, q_out);
    return DP_KIN_UNREACHABLE;
}

/*
 * Whether dp_kin_ik would return DP_KIN_OK for p, without building its answer: the hand angle *hint
 * first (one config_at), else the arcs, *hint then moved to the middle of the admissible arc found.
 * The check walks its samples in order, so the last point's arc middle almost always serves the next
 * point at once (about 1 config_at per sample instead of limit_angles + up to 12 config_at + the nudge).
 * The verdict is dp_kin_ik's whatever the hint: admissibility is constant on each arc between limit
 * angles, so "the hint is admissible or some arc is" is the same set as "0 is or some arc is", up to
 * rounding exactly on a limit angle (test_icub_kin compares the two checks on random arms and areas).
 */
static bool reachable(const dp_kin_arm_t *arm, const double p[2], double *hint)
{
    double q[3];
    if (config_at(arm, p, *hint, q))
        return true;
    kin_arc_t a;
    if (!nearest_arc(arm, p, wrap_2pi(*hint), &a))
        return false;
    *hint = a.mid;
    return true;
}

/* Whether every point of the segment a-b sampled at <= step is reachable. */
static bool segment_reachable(const dp_kin_arm_t *arm, double ax, double ay, double bx, double by, double step,
                              double *hint)
{
    double len = hypot(bx - ax, by - ay);
    long n = (long)ceil(len / step);
    if (n < 1)
        n = 1;
    for (long i = 0; i <= n; i++) {
        double s = (double)i / (double)n;
        double p[2] = {ax + s * (bx - ax), ay + s * (by - ay)};
        if (!reachable(arm, p, hint))
            return false;
    }
    return true;
}

dp_status_t dp_kin_check_area(const dp_kin_arm_t *arm, const double origin[2], const double size[2], double margin)
{
    DP_ASSERT(arm != NULL && origin != NULL && size != NULL);
    if (!isfinite(origin[0]) || !isfinite(origin[1]) || !isfinite(size[0]) || !isfinite(size[1]) || !isfinite(margin))
        return DP_E_NOTFINITE;
    if (!(size[0] > 0.0 && size[1] > 0.0 && margin >= 0.0))
        return DP_E_RANGE;
    const double step = DP_KIN_AREA_CHECK_STEP;
    const double lo[2] = {origin[0] - 0.5 * size[0], origin[1] - 0.5 * size[1]};
    const double hi[2] = {origin[0] + 0.5 * size[0], origin[1] + 0.5 * size[1]};
    double hint = 0.0; /* the hand angle tried first: the last sample's (reachable) */

    /* Interior: a grid of the bounding box of the grown area, keeping the points within margin of it. */
    long nx = (long)ceil((hi[0] - lo[0] + 2.0 * margin) / step);
    long ny = (long)ceil((hi[1] - lo[1] + 2.0 * margin) / step);
    for (long i = 0; i <= nx; i++) {
        double x = lo[0] - margin + (hi[0] - lo[0] + 2.0 * margin) * (double)i / (double)nx;
        double dx = x < lo[0] ? lo[0] - x : (x > hi[0] ? x - hi[0] : 0.0);
        for (long k = 0; k <= ny; k++) {
            double y = lo[1] - margin + (hi[1] - lo[1] + 2.0 * margin) * (double)k / (double)ny;
            double dy = y < lo[1] ? lo[1] - y : (y > hi[1] ? y - hi[1] : 0.0);
            if (hypot(dx, dy) > margin)
                continue;
            double p[2] = {x, y};
            if (!reachable(arm, p, &hint))
                return DP_E_RANGE;
        }
    }

    /* Outline: the four sides pushed out by margin, and the corners' quarter circles. */
    const double h = 0.5 * step;
    if (!segment_reachable(arm, lo[0], lo[1] - margin, hi[0], lo[1] - margin, h, &hint) ||
        !segment_reachable(arm, lo[0], hi[1] + margin, hi[0], hi[1] + margin, h, &hint) ||
        !segment_reachable(arm, lo[0] - margin, lo[1], lo[0] - margin, hi[1], h, &hint) ||
        !segment_reachable(arm, hi[0] + margin, lo[1], hi[0] + margin, hi[1], h, &hint))
        return DP_E_RANGE;
    long nc = (long)ceil(0.5 * KIN_PI * margin / h);
    if (nc < 1)
        nc = 1;
    for (int c = 0; c < 4; c++) {
        double cx = (c & 1) ? hi[0] : lo[0];
        double cy = (c & 2) ? hi[1] : lo[1];
        /* Quadrant facing away from the area: corner (hi, hi) faces [0, pi/2], and so on. */
        double a0 = (c & 1) ? ((c & 2) ? 0.0 : -0.5 * KIN_PI) : ((c & 2) ? 0.5 * KIN_PI : KIN_PI);
        for (long i = 0; i <= nc; i++) {
            double a = a0 + 0.5 * KIN_PI * (double)i / (double)nc;
            double p[2] = {cx + margin * cos(a), cy + margin * sin(a)};
            if (!reachable(arm, p, &hint))
                return DP_E_RANGE;
        }
    }
    return DP_OK;
}
