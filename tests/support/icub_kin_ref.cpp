// Independent references for the icub_kin tests: damped-least-squares IK with Eigen, geometric IK at a hand angle.
#include "icub_kin_ref.h"

#include <Eigen/Dense>
#include <cmath>

namespace {

const double kPi = 3.14159265358979323846;

double wrap(double a)
{
    return std::remainder(a, 2.0 * kPi);
}

// Tip and hand angle; the Jacobian of (x, y, phi).
void task(const double l[3], const Eigen::Vector3d &q, Eigen::Vector3d &f, Eigen::Matrix3d &J)
{
    Eigen::Vector3d th(q(0), q(0) + q(1), q(0) + q(1) + q(2));
    f.setZero();
    J.setZero();
    for (int i = 0; i < 3; i++) {
        f(0) += l[i] * std::cos(th(i));
        f(1) += l[i] * std::sin(th(i));
        for (int j = 0; j <= i; j++) {
            J(0, j) -= l[i] * std::sin(th(i));
            J(1, j) += l[i] * std::cos(th(i));
        }
    }
    f(2) = th(2);
    J.row(2).setOnes();
}

} // namespace

extern "C" int dp_ref_kin_ik_dls(const double links[3], const double q_min[3], const double q_max[3],
                                 const double target[2], const double *phi, const double q_start[3], double q_out[3])
{
    const Eigen::Vector3d lo(q_min[0], q_min[1], q_min[2]), hi(q_max[0], q_max[1], q_max[2]);
    Eigen::Vector3d q(q_start[0], q_start[1], q_start[2]);
    q = q.cwiseMax(lo).cwiseMin(hi);
    const int m = phi ? 3 : 2;
    auto error = [&](const Eigen::Vector3d &qq, Eigen::VectorXd &e, Eigen::MatrixXd &Jm) {
        Eigen::Vector3d f;
        Eigen::Matrix3d J;
        task(links, qq, f, J);
        e.resize(m);
        e(0) = target[0] - f(0);
        e(1) = target[1] - f(1);
        if (phi)
            e(2) = wrap(*phi - f(2));
        Jm = J.topRows(m);
    };
    Eigen::VectorXd e;
    Eigen::MatrixXd J;
    error(q, e, J);
    double lambda = 1e-2; // m: damping, adapted as in Levenberg-Marquardt
    int it = 0;
    for (; it < 500; it++) {
        if (e.head(2).norm() <= 1e-12 && (!phi || std::fabs(e(2)) <= 1e-12))
            break;
        Eigen::MatrixXd A = J * J.transpose() + lambda * lambda * Eigen::MatrixXd::Identity(m, m);
        Eigen::Vector3d dq = J.transpose() * A.ldlt().solve(e);
        Eigen::Vector3d qn = (q + dq).cwiseMax(lo).cwiseMin(hi);
        Eigen::VectorXd en;
        Eigen::MatrixXd Jn;
        error(qn, en, Jn);
        if (en.norm() < e.norm()) {
            q = qn;
            e = en;
            J = Jn;
            lambda = std::fmax(lambda * 0.3, 1e-9);
        } else {
            lambda *= 4.0;
            if (lambda > 1e3)
                break;
        }
    }
    for (int i = 0; i < 3; i++)
        q_out[i] = q(i);
    bool ok = e.head(2).norm() <= 1e-12 && (!phi || std::fabs(e(2)) <= 1e-12);
    return ok ? it : -1;
}

extern "C" int dp_ref_kin_at_phi(const double links[3], const double q_min[3], const double q_max[3],
                                 const double target[2], double phi, double tol, double q_out[3])
{
    const double l1 = links[0], l2 = links[1], l3 = links[2];
    const Eigen::Vector2d u(std::cos(phi), std::sin(phi));
    const Eigen::Vector2d w = Eigen::Vector2d(target[0], target[1]) - l3 * u;
    const double r = w.norm();
    if (r > l1 + l2 || r < std::fabs(l1 - l2) || r == 0.0)
        return 0;
    // Elbow: on the circle of radius l1 around the shoulder and l2 around the wrist point.
    const double a = (r * r + l1 * l1 - l2 * l2) / (2.0 * r);
    const double h = std::sqrt(std::fmax(l1 * l1 - a * a, 0.0));
    const Eigen::Vector2d wh = w / r, perp(-wh(1), wh(0));
    const Eigen::Vector2d e = a * wh - h * perp; // right of the shoulder-wrist line: flexed elbow
    const Eigen::Vector2d fa = w - e;
    auto angle = [](const Eigen::Vector2d &from, const Eigen::Vector2d &to) {
        return std::atan2(from(0) * to(1) - from(1) * to(0), from.dot(to));
    };
    q_out[0] = std::atan2(e(1), e(0));
    q_out[1] = angle(e, fa);
    q_out[2] = angle(fa, u);
    for (int i = 0; i < 3; i++)
        if (!(q_out[i] >= q_min[i] - tol && q_out[i] <= q_max[i] + tol))
            return 0;
    return 1;
}
