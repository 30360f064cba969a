/* PNG output of the renderer: 8-bit RGB, zlib level 3 and no row filter (fast, and the same bytes every time). */
#include "dacpaint/render.h"

#include "dacpaint/atomic_file.h"

#include <errno.h>
#include <png.h>
#include <setjmp.h>
#include <stdlib.h>

/* libpng's longjmp may clobber locals, so the state it must not lose lives in this struct. */
typedef struct {
    dp_atomic_file_t file;
    png_structp png;
    png_infop info;
    png_bytep *rows;
} png_job_t;

static int encode(png_job_t *job, const uint8_t *rgb, int w, int h)
{
    if (setjmp(png_jmpbuf(job->png)))
        return -1;
    png_init_io(job->png, job->file.f);
    png_set_IHDR(job->png, job->info, (png_uint_32)w, (png_uint_32)h, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    /* filtering and higher levels cost 4x the time for ~20% smaller files of these flat pictures */
    png_set_filter(job->png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
    png_set_compression_level(job->png, 3);
    for (int y = 0; y < h; ++y)
        job->rows[y] = (png_bytep)(rgb + (size_t)y * (size_t)w * 3);
    png_set_rows(job->png, job->info, job->rows);
    png_write_png(job->png, job->info, PNG_TRANSFORM_IDENTITY, NULL);
    return 0;
}

int dp_render_png_stage(const char *path, const uint8_t *rgb, int w, int h, dp_atomic_file_t *out)
{
    if (w <= 0 || h <= 0 || !rgb) {
        errno = EINVAL;
        return -1;
    }
    png_job_t job = {0};
    job.rows = malloc((size_t)h * sizeof *job.rows);
    if (!job.rows) {
        errno = ENOMEM;
        return -1;
    }
    if (dp_atomic_open(&job.file, path) != 0) {
        free(job.rows);
        return -1;
    }
    int rc = -1;
    job.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    if (job.png)
        job.info = png_create_info_struct(job.png);
    if (job.png && job.info)
        rc = encode(&job, rgb, w, h);
    png_destroy_write_struct(&job.png, &job.info);
    free(job.rows);
    if (rc != 0) {
        dp_atomic_abort(&job.file);
        errno = EIO;
        return -1;
    }
    *out = job.file;
    return 0;
}

int dp_render_write_png(const char *path, const uint8_t *rgb, int w, int h)
{
    dp_atomic_file_t a;
    if (dp_render_png_stage(path, rgb, w, h, &a) != 0)
        return -1;
    return dp_atomic_commit(&a);
}
