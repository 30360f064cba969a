// Double-precision reference of the cerebellum with Eigen vectors; p(k-D) from a stored history, not a second bank.
#include "cereb_ref.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <deque>

struct dp_ref_cereb {
    int n = 0; // replicas
    int D = 0; // delay, iterations
    double thresholds[DP_CEREB_N_CS] = {};
    Eigen::ArrayXd a, b; // per basis (5n), the replica's gains
    Eigen::ArrayXd u, p, w;
    std::deque<Eigen::ArrayXd> p_hist; // p_{k-1}, ..., p_{k-D}
    std::deque<double> cr_hist;        // CR_{k-1}, ..., CR_{k-D}
    double eta = 0, k_noi = 0, w_max = 0;
    double update_lsb = 0; // 0: exact updates
};

static dp_ref_cereb_t *make(int n, int D, const double *ar, const double *bd, double eta, double k_noi, double w_max)
{
    auto *r = new dp_ref_cereb;
    r->n = n;
    r->D = D;
    int N = DP_CEREB_N_CS * n;
    r->a.resize(N);
    r->b.resize(N);
    for (int i = 0; i < DP_CEREB_N_CS; ++i)
        for (int j = 0; j < n; ++j) {
            r->a[i * n + j] = ar[j];
            r->b[i * n + j] = bd[j];
        }
    r->u = Eigen::ArrayXd::Zero(N);
    r->p = Eigen::ArrayXd::Zero(N);
    r->w = Eigen::ArrayXd::Zero(N);
    r->eta = eta;
    r->k_noi = k_noi;
    r->w_max = w_max;
    return r;
}

extern "C" dp_ref_cereb_t *dp_ref_cereb_create(const dp_config_t *cfg)
{
    double ar[DP_CEREB_MAX_REPLICAS], bd[DP_CEREB_MAX_REPLICAS];
    for (int j = 0; j < cfg->replicas; ++j) {
        ar[j] = std::exp(-cfg->period / cfg->tau_rise[j]);
        bd[j] = std::exp(-cfg->period / cfg->tau_decay[j]);
    }
    int D = (int)std::lround(cfg->delta / cfg->period);
    return make(cfg->replicas, D, ar, bd, cfg->eta, cfg->k_noi, cfg->weight_limit);
}

extern "C" dp_ref_cereb_t *dp_ref_cereb_create_fixed(const dp_cereb_config_t *fc)
{
    double ar[DP_CEREB_MAX_REPLICAS], bd[DP_CEREB_MAX_REPLICAS];
    for (int j = 0; j < fc->n_replicas; ++j) {
        ar[j] = 1.0 - fc->c_rise_q31[j] / 2147483648.0;
        bd[j] = 1.0 - fc->c_decay_q31[j] / 2147483648.0;
    }
    return make(fc->n_replicas, fc->delay, ar, bd, fc->eta_q31 / 2147483648.0, fc->k_noi_q30 / 1073741824.0,
                fc->w_max_q28 / 268435456.0);
}

extern "C" void dp_ref_cereb_destroy(dp_ref_cereb_t *r)
{
    delete r;
}

extern "C" void dp_ref_cereb_set_update_lsb(dp_ref_cereb_t *r, double lsb)
{
    r->update_lsb = lsb;
}

extern "C" void dp_ref_cereb_step(dp_ref_cereb_t *r, uint8_t cs, double us, double *cr_out, double *e_out)
{
    const int n = r->n, N = DP_CEREB_N_CS * n;
    Eigen::ArrayXd x(N);
    for (int i = 0; i < DP_CEREB_N_CS; ++i)
        x.segment(i * n, n).setConstant((cs >> i) & 1 ? 1.0 : 0.0);
    r->u = r->a * r->u + (1.0 - r->a) * x;
    r->p = r->b * r->p + (1.0 - r->b) * r->u;
    double cr = std::clamp((r->w * r->p).sum(), 0.0, 1.0);
    us = std::clamp(us, 0.0, 1.0);

    Eigen::ArrayXd pd = Eigen::ArrayXd::Zero(N);
    double crd = 0.0;
    if (r->D == 0) {
        pd = r->p;
        crd = cr;
    } else if ((int)r->p_hist.size() == r->D) {
        pd = r->p_hist.back();
        crd = r->cr_hist.back();
    }
    double e = us - r->k_noi * crd;
    Eigen::ArrayXd dw = r->eta * e * pd;
    if (r->update_lsb > 0)
        dw = (dw / r->update_lsb + 0.5).floor() * r->update_lsb;
    r->w = (r->w + dw).max(-r->w_max).min(r->w_max);
    if (r->D > 0) {
        r->p_hist.push_front(r->p);
        r->cr_hist.push_front(cr);
        if ((int)r->p_hist.size() > r->D) {
            r->p_hist.pop_back();
            r->cr_hist.pop_back();
        }
    }
    *cr_out = cr;
    *e_out = e;
}

extern "C" double dp_ref_cereb_p(const dp_ref_cereb_t *r, int b)
{
    return r->p[b];
}

extern "C" double dp_ref_cereb_w(const dp_ref_cereb_t *r, int b)
{
    return r->w[b];
}
