"""The cffi builder of dacpaint._native (API mode): our headers, our static libraries, the glue object.

Used by `make python` (mk/python.mk) and by setup.py (`pip install ./python`). Both first run
`make python-link`, which builds the position-independent static libraries and the glue object
and writes build/python/link.txt: one argument per line, the objects and libraries to link.

    python3 python/build_ffi.py OUT_DIR TMP_DIR     writes OUT_DIR/_native.<abi>.so
"""

import os
import shutil
import sys

import cffi

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LINK_FILE = os.path.join(ROOT, "build", "python", "link.txt")

# Only what the package uses. `...;` lets the compiler fill in the rest of a struct (sizes and
# offsets come from the real headers, so a layout change cannot go unnoticed or misread).
CDEF = r"""
typedef enum {
    DP_OK = 0, DP_E_RANGE = 1, DP_E_CAPACITY = 2, DP_E_FORMAT = 3, DP_E_VERSION = 4,
    DP_E_MISMATCH = 5, DP_E_NOTFINITE = 6
} dp_status_t;

#define DP_CEREB_N_CS ...
#define DP_CEREB_MAX_BASES ...
#define DP_CEREB_SAVE_HEADER_BYTES ...
#define PYDP_ERR_LEN ...
#define DP_SUMMARY_N_COLUMNS ...
const char *dp_summary_column(size_t i);

typedef struct { long iterations; unsigned long seed; int render_size[2]; bool push; ...; } dp_config_t;
typedef struct { char file[4096]; unsigned long line; unsigned long column; char message[1024]; } dp_error_t;
void dp_config_default(dp_config_t *cfg);
int dp_config_load_string(dp_config_t *cfg, const char *text, size_t len, const char *name, dp_error_t *err);
int dp_config_load_file(dp_config_t *cfg, const char *path, dp_error_t *err);
int dp_config_check(const dp_config_t *cfg, dp_error_t *err);
typedef struct {
    const char *key; const char *value; size_t len; unsigned long line, column; unsigned long key_line, key_column;
} dp_config_override_t;
int dp_config_override(dp_config_t *cfg, const dp_config_override_t *ov, size_t n, const char *file,
                       dp_error_t *err);
int dp_run_check(const dp_config_t *cfg, dp_error_t *err);

typedef struct { uint8_t n_replicas; uint16_t delay; ...; } dp_cereb_config_t;
typedef struct { uint32_t w_sat; uint32_t cr_low; uint32_t cr_high; uint32_t us_clamp; } dp_cereb_stats_t;
typedef struct { dp_cereb_config_t cfg; uint32_t k; uint8_t learning; dp_cereb_stats_t stats; ...; } dp_cereb_t;
typedef struct { int32_t cr_q30; int32_t e_q30; } dp_cereb_out_t;
void dp_cereb_reset(dp_cereb_t *c, int keep_weights);
void dp_cereb_step(dp_cereb_t *c, uint8_t cs, int32_t us_q30, dp_cereb_out_t *out);
size_t dp_cereb_save_size(const dp_cereb_t *c);
size_t dp_cereb_save(const dp_cereb_t *c, uint8_t *buf, size_t cap);
dp_status_t dp_cereb_load(dp_cereb_t *c, const uint8_t *buf, size_t len);
int32_t dp_q30_from_double_sat(double v);

typedef struct {
    uint32_t explore_clipped; uint32_t home_clipped; uint32_t h_clamp; uint32_t go_home;
    uint32_t anticipations; uint32_t explorations; uint32_t corrections;
} dp_reactive_stats_t;
typedef struct { dp_reactive_stats_t stats; ...; } dp_reactive_t;
typedef struct { dp_cereb_t cereb; dp_reactive_t reactive; uint8_t adaptive; ...; } dp_ctrl_t;
typedef struct {
    int32_t target_q24[2]; int32_t h_q30; int32_t cr_q30; int32_t e_q30;
    uint8_t cs; uint8_t new_target; uint8_t mode; uint8_t cause; ...;
} dp_ctrl_out_t;

typedef enum { DP_MODE_EXPLORE = 0, DP_MODE_HOME_GRASP = 1, DP_MODE_HOME_ANTICIP = 2 } dp_mode_t;
typedef struct {
    long k; double x; double y; double d; int inside; uint8_t cs; double us; double cr; double h;
    dp_mode_t mode; double tx; double ty; double q[3]; int shape_index; int issued;
    double dir; int dir_valid; double skin_conf; ...;
} dp_trace_row_t;
typedef struct { dp_trace_row_t *rows; size_t n; size_t cap; int vision; } dp_trace_t;

typedef struct {
    long iterations; long us_episodes; double us_width_mean; double us_width_std; double us_frac;
    double us_frac_first; double us_frac_last; double outside_frac; double coverage; double spill;
    long anticipations; long first_anticipation; double rim_coverage; ...;
} dp_metrics_t;

typedef struct { dp_cereb_t c; ...; } pydp_cereb_t;
dp_status_t pydp_cereb_init(pydp_cereb_t *p, const dp_config_t *cfg, char *err, size_t err_len);
void pydp_cereb_replay(pydp_cereb_t *p, const uint8_t *cs, const double *us, size_t n, double *cr, double *e);
void pydp_cs_pack(const uint8_t *rows, size_t n, uint8_t *masks);
size_t pydp_weights(const dp_cereb_t *c, double *w, size_t cap);
const char *dp_status_message(dp_status_t st);
int dp_error_format(const dp_error_t *err, char *buf, size_t len);

typedef struct { dp_ctrl_t ctrl; ...; } pydp_ctrl_t;
int pydp_ctrl_init(pydp_ctrl_t *p, const dp_config_t *cfg, uint32_t seed, int adaptive, char *err, size_t err_len);
dp_status_t pydp_ctrl_load(pydp_ctrl_t *p, const uint8_t *buf, size_t len);
void pydp_ctrl_step(pydp_ctrl_t *p, const double xy[2], double d, double us, dp_ctrl_out_t *out);

int pydp_config_yaml(const dp_config_t *cfg, char **text, size_t *len);
void pydp_free(void *p);

typedef struct {
    dp_trace_t trace; dp_metrics_t metrics; double weights[...]; size_t n_weights;
    uint8_t *saved; size_t saved_len;
} pydp_run_result_t;
int pydp_run(const dp_config_t *cfg, int adaptive, uint32_t seed, const uint8_t *state, size_t state_len,
             pydp_run_result_t *res, char *err, size_t err_len);
void pydp_run_result_free(pydp_run_result_t *res);
typedef struct {
    uint16_t width; uint16_t height; uint8_t ink_max; uint8_t marker_min; uint8_t marker_low; ...;
} dp_vision_config_t;
typedef struct {
    int32_t d_q24; int32_t sd_q24; int32_t pen_q24[2]; int32_t pen_px_q8[2]; uint32_t edge_d2;
    uint16_t marker_pixels; uint8_t cs; uint8_t seen; uint8_t side_known;
} dp_vision_out_t;
typedef struct { dp_vision_config_t cfg; uint32_t frames; uint32_t unseen; ...; } dp_vision_t;
typedef struct { dp_vision_t v; ...; } pydp_vision_t;
int pydp_vision_init(pydp_vision_t *p, const dp_config_t *cfg, char *err, size_t err_len);
void pydp_vision_step(pydp_vision_t *p, const uint8_t *img, dp_vision_out_t *out);
int pydp_vision_frame(pydp_vision_t *p, const double pen[2], uint8_t *img);
void pydp_vision_free(pydp_vision_t *p);
int pydp_render_painting(const dp_config_t *cfg, const dp_trace_t *t, const char *title, const char *png_path,
                         char *err, size_t err_len);
"""


def link_args():
    """The objects and libraries `make python-link` listed, one per line."""
    try:
        with open(LINK_FILE, encoding="utf-8") as f:
            return [line.strip() for line in f if line.strip()]
    except OSError as e:
        sys.exit("build_ffi.py: %s: %s (run `make python-link` first)" % (LINK_FILE, e.strerror))


def make_builder():
    args = link_args()
    objects = [a for a in args if not a.startswith("-")]
    flags = [a for a in args if a.startswith("-")]
    ffi = cffi.FFI()
    ffi.cdef(CDEF)
    ffi.set_source(
        "dacpaint._native",
        '#include "dacpaint_py.h"\n#include "dacpaint/coeffs.h"\n#include "dacpaint/protocol.h"\n',
        include_dirs=[os.path.join(ROOT, "include"), os.path.join(ROOT, "python", "csrc")],
        extra_compile_args=["-O2", "-ffp-contract=off"],
        extra_objects=objects,
        # The library's symbols stay inside the module: nothing of it is exported to other extensions.
        extra_link_args=["-Wl,--exclude-libs,ALL"] + flags,
    )
    return ffi


# setup.py's cffi_modules entry.
ffibuilder = make_builder() if __name__ != "__main__" else None


def main(argv):
    if len(argv) != 3:
        sys.exit("usage: build_ffi.py OUT_DIR TMP_DIR")
    out_dir, tmp_dir = (os.path.abspath(a) for a in argv[1:])
    os.makedirs(tmp_dir, exist_ok=True)
    built = make_builder().compile(tmpdir=tmp_dir, verbose=False)
    os.makedirs(out_dir, exist_ok=True)
    target = os.path.join(out_dir, os.path.basename(built))
    shutil.copyfile(built, target + ".tmp")
    os.replace(target + ".tmp", target)


if __name__ == "__main__":
    main(sys.argv)
