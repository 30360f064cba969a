// Every public header from C++: each is included here (mk/headers.mk also compiles each alone as C99 and C++),
// and one function of each is called, so a header without its extern "C" guard fails to link.
#include <CUnit/CUnit.h>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "dacpaint/assert.h"
#include "dacpaint/atomic_file.h"
#include "dacpaint/cereb.h"
#include "dacpaint/coeffs.h"
#include "dacpaint/config.h"
#include "dacpaint/config_map.h"
#include "dacpaint/context.h"
#include "dacpaint/core_math.h"
#include "dacpaint/crc32.h"
#include "dacpaint/ctrl.h"
#include "dacpaint/dirzones.h"
#include "dacpaint/error.h"
#include "dacpaint/experiment.h"
#include "dacpaint/file_read.h"
#include "dacpaint/fixed.h"
#include "dacpaint/hil.h"
#include "dacpaint/icub_kin.h"
#include "dacpaint/link.h"
#include "dacpaint/live.h"
#include "dacpaint/num.h"
#include "dacpaint/protocol.h"
#include "dacpaint/reactable.h"
#include "dacpaint/reactive.h"
#include "dacpaint/render.h"
#include "dacpaint/replay.h"
#include "dacpaint/rng.h"
#include "dacpaint/shape.h"
#include "dacpaint/sim2d.h"
#include "dacpaint/skin.h"
#include "dacpaint/skin_sim.h"
#include "dacpaint/status.h"
#include "dacpaint/sweep.h"
#include "dacpaint/teacher.h"
#include "dacpaint/trace.h"
#include "support/cu_run.h"

// The config and its map to every def: config.h, config_map.h, coeffs.h, cereb.h, reactive.h, context.h,
// sim2d.h, icub_kin.h, teacher.h, render.h, experiment.h (metrics) and ctrl.h, called from C++.
static void test_config_and_defs(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    dp_error_t err;
    CU_ASSERT_EQUAL(dp_config_check(&cfg, &err), 0);
    dp_cereb_config_t cc;
    dp_reactive_config_t rc;
    dp_context_config_t xc;
    CU_ASSERT_EQUAL(dp_config_map_cereb(&cfg, &cc, nullptr), DP_OK);
    CU_ASSERT_EQUAL(dp_config_map_reactive(&cfg, 1, &rc, nullptr), DP_OK);
    CU_ASSERT_EQUAL(dp_config_map_context(&cfg, &xc, nullptr), DP_OK);
    dp_arm2d_def_t arm;
    CU_ASSERT_EQUAL(dp_config_map_arm2d(&cfg, &arm), DP_ARM2D_OK);
    CU_ASSERT_EQUAL(arm.substeps, dp_arm2d_substeps(cfg.physics_rate, cfg.period));
    dp_kin_arm_t kin;
    CU_ASSERT_EQUAL(dp_config_map_kin(&cfg, &kin), DP_OK);
    dp_teacher_params_t tp;
    dp_config_map_teacher(&cfg, &tp);
    CU_ASSERT_DOUBLE_EQUAL(tp.period, cfg.period, 0.0);
    dp_render_scene_t scene;
    dp_config_map_scene(&cfg, &scene);
    CU_ASSERT_EQUAL(scene.n_shapes, 1u);
    dp_metrics_def_t md;
    dp_config_map_metrics(&cfg, &md);
    CU_ASSERT_EQUAL(md.n_shapes, 1u);
    int32_t q30 = 0;
    CU_ASSERT_EQUAL(dp_q30_from_double(0.5, &q30), DP_OK);
    CU_ASSERT_EQUAL(q30, DP_Q30_ONE / 2);
    static dp_cereb_storage_t mem;
    static dp_ctrl_t ctrl;
    CU_ASSERT_EQUAL(dp_ctrl_init(&ctrl, &cc, dp_cereb_storage_mem(&mem), &rc, 1), DP_OK);
    CU_ASSERT(dp_cereb_save_size(&ctrl.cereb) > 0u);
}

// The modules below the experiment, each through its own def: shape.h, reactable.h, rng.h, core_math.h.
static void test_modules(void)
{
    dp_shape_def_t def;
    std::memset(&def, 0, sizeof def);
    def.type = DP_SHAPE_CIRCLE;
    def.size = 0.1;
    dp_shape_t s;
    CU_ASSERT_EQUAL(dp_shape_init(&s, &def), DP_SHAPE_OK);
    CU_ASSERT_STRING_EQUAL(dp_shape_type_name(def.type), "circle");
    dp_rng_t rng;
    dp_rng_seed(&rng, 1, 0);
    const double at[2] = {0.0, 0.0};
    dp_reactable_reading_t rd;
    dp_reactable_read(&s, at, 0.0, &rng, &rd);
    CU_ASSERT(rd.inside);
    dp_crng_t cr;
    dp_crng_seed(&cr, 1);
    CU_ASSERT_EQUAL(dp_isqrt_u64(81u), 9u);
    CU_ASSERT_EQUAL(dp_sin_q30(0), 0);
    uint32_t turn = 1;
    CU_ASSERT_EQUAL(dp_polar_q30(0, 0, &turn), 0);
    /* the skin: its def, the decoder's config and one empty frame (issue #23) */
    dp_skin_def_t sd;
    dp_skin_def_default(&sd);
    dp_skin_config_t sc;
    CU_ASSERT_EQUAL(dp_skin_decoder_config(&sd, 0.15, &sc), DP_OK);
    static dp_skin_frame_t frame;
    dp_skin_out_t so;
    dp_skin_decode(&sc, &frame, 0u, &so);
    CU_ASSERT_EQUAL(so.n_active, 0u);
    static dp_dirzones_t z;
    static dp_dirzones_storage_t zm;
    dp_cereb_config_t zc;
    dp_config_t zcfg;
    dp_config_default(&zcfg);
    CU_ASSERT_FATAL(dp_config_map_cereb(&zcfg, &zc, nullptr) == DP_OK);
    CU_ASSERT_EQUAL(dp_dirzones_init(&z, &zc, &zm), DP_OK);
}

// The host helpers: error.h, num.h, protocol.h, replay.h, trace.h, file_read.h, atomic_file.h, sweep.h, live.h,
// render.h.
static void test_host_helpers(void)
{
    dp_error_t e;
    dp_error_set_at(&e, "f.yaml", 3, 4, "bad %s", "value");
    char line[600];
    dp_error_format(&e, line, sizeof line);
    CU_ASSERT_STRING_EQUAL(line, "f.yaml:3:4: bad value");
    dp_error_set(&e, "plain");
    dp_error_format(&e, line, sizeof line);
    CU_ASSERT_STRING_EQUAL(line, "plain");
    dp_protocol_def_t pd; // protocol.h
    dp_protocol_def_default(&pd);
    CU_ASSERT(pd.traces == 1 && pd.out_dir == nullptr);
    CU_ASSERT_STRING_EQUAL(dp_summary_column(0), "condition");
    CU_ASSERT_STRING_EQUAL(dp_status_message(DP_E_RANGE), "a parameter is outside its range");
    long long v = 0;
    CU_ASSERT_EQUAL(dp_num_parse_integer("42", 2, &v), DP_NUM_OK);
    CU_ASSERT_EQUAL(v, 42);
    dp_replay_row_t row;
    dp_num_locale_t g;
    CU_ASSERT_FATAL(dp_num_locale_enter(&g) == 0);
    CU_ASSERT_EQUAL(dp_replay_parse_row("1,0,0,0,0,1,0.5", 15, &row, &e), 0);
    dp_num_locale_leave(&g);
    CU_ASSERT_EQUAL(row.cs, 16u);
    dp_trace_t t;
    std::memset(&t, 0, sizeof t);
    CU_ASSERT_EQUAL(dp_trace_read_csv(&t, "/nonexistent-dir/x.csv", &e), -1);
    size_t len = 0;
    CU_ASSERT_PTR_NULL(dp_file_read_all("/nonexistent-dir/x", 16, &len));
    dp_atomic_file_t a;
    CU_ASSERT_EQUAL(dp_atomic_open(&a, "/nonexistent-dir/x"), -1);
    CU_ASSERT_PTR_NULL(dp_sweep_load("/nonexistent-dir/x.yaml", &e));
    dp_live_def_t ld;
    dp_live_def_default(&ld);
    CU_ASSERT(ld.speed > 0.0);
    dp_render_painting_opts_t po;
    dp_render_painting_opts_default(&po);
    CU_ASSERT_EQUAL(po.shape_index, -1);
    CU_ASSERT_STRING_EQUAL(dp_condition_name(DP_COND_ADAPTIVE), "adaptive");
    const uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
    CU_ASSERT_EQUAL(dp_crc32(check, sizeof check), 0xCBF43926u);
    uint8_t wire[DP_LINK_MAX_WIRE];
    CU_ASSERT(dp_link_encode(DP_LINK_HELLO, 1, check, sizeof check, wire, sizeof wire) > 0);
    dp_hil_def_t hd;
    dp_hil_def_default(&hd);
    hd.target = "/nonexistent-dir/tty";
    CU_ASSERT_PTR_NULL(dp_hil_open(&hd, &e));
}

int main(void)
{
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite("headers", nullptr, nullptr);
    CU_add_test(s, "C++: config and the map to every def", test_config_and_defs);
    CU_add_test(s, "C++: modules below the experiment", test_modules);
    CU_add_test(s, "C++: host helpers", test_host_helpers);
    return dp_cu_run();
}
