/* Unit tests of the core and the device protocol, on the host build.
 *
 *     core_tests VECTOR_DIR
 *
 * Checks the wide arithmetic against the compiler's 128-bit integers, the
 * square roots and normalisation against their definitions, the renderer on
 * cases with a known answer, and the framing and scene decoding against the
 * golden vectors that host/fixray/protocol.py is checked against too. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../firmware/core/fr_cull.h"
#include "../../firmware/core/fr_render.h"
#include "../../firmware/proto/fr_cobs.h"
#include "../../firmware/proto/fr_crc32.h"
#include "../../firmware/proto/fr_device.h"
#include "../../firmware/proto/fr_pixels.h"
#include "../../firmware/proto/fr_scene_decode.h"
#include "../../firmware/proto/fr_wire.h"
#include "cobs_tx.h"

static int failures, checks;

#define CHECK(cond, ...)                                                      \
    do {                                                                      \
        checks++;                                                             \
        if (!(cond)) {                                                        \
            failures++;                                                       \
            fprintf(stderr, "%s:%d: check failed: %s: ", __FILE__, __LINE__, #cond); \
            fprintf(stderr, __VA_ARGS__);                                     \
            fputc('\n', stderr);                                              \
        }                                                                     \
    } while (0)

__extension__ typedef __int128 i128;
__extension__ typedef unsigned __int128 u128;

#include "xorshift.h"
static int64_t rnd_signed(unsigned bits)
{
    int64_t v = (int64_t)(rnd() >> (64 - bits));
    return (rnd() & 1) ? -v : v;
}

static i128 to_i128(fr_i128 x)
{
    return (i128)(((u128)x.hi << 64) | x.lo);
}

static void test_wide(void)
{
    int i;
    for (i = 0; i < 200000; i++) {
        int64_t a = rnd_signed(1 + (unsigned)(rnd() % 62));
        int64_t b = rnd_signed(1 + (unsigned)(rnd() % 62));
        i128 want = (i128)a * b;
        fr_i128 got = fr_mul128(a, b);
        CHECK(to_i128(got) == want, "mul128(%lld, %lld)", (long long)a, (long long)b);
        CHECK(to_i128(fr_i128_add(got, fr_i128_from(a))) == want + a, "add");
        CHECK(to_i128(fr_i128_sub(got, fr_i128_from(b))) == want - b, "sub");
        CHECK(fr_i128_neg_p(got) == (want < 0), "sign");
        {
            uint32_t k = (uint32_t)(rnd() >> (rnd() % 64));
            i128 small = want >> 40;   /* |small| < 2^84: small * k fits */
            fr_i128 sm;
            sm.lo = (uint64_t)(u128)small;
            sm.hi = (uint64_t)((u128)small >> 64);
            CHECK(to_i128(fr_i128_mul_u32(sm, k)) == small * (i128)k, "i128_mul_u32 by %u", k);
        }
        CHECK(fr_asr(a, 3) == (int64_t)floor((double)a / 8.0) || llabs(a) > (1LL << 52),
              "asr %lld", (long long)a);
    }
    if (failures) return;
}

static void test_isqrt(void)
{
    uint64_t x;
    int i;
    for (x = 0; x < 70000; x++) {
        uint64_t r = fr_isqrt64(x);
        CHECK(r * r <= x && (r + 1) * (r + 1) > x, "isqrt64(%llu) = %llu",
              (unsigned long long)x, (unsigned long long)r);
    }
    for (i = 0; i < 100000; i++) {
        uint64_t v = rnd() >> (rnd() % 64);
        u128 r = fr_isqrt64(v);
        CHECK(r * r <= v && (r + 1) * (r + 1) > v, "isqrt64(%llu)", (unsigned long long)v);
    }
    for (i = 0; i < 100000; i++) {
        fr_i128 v;
        double want, got;
        v.hi = rnd() >> (rnd() % 62 + 2);
        v.lo = rnd();
        want = sqrt((double)v.hi * 18446744073709551616.0 + (double)v.lo);
        got = (double)fr_isqrt128(v);
        CHECK(fabs(got - want) <= want * 1e-9 + 1.0, "isqrt128 %g vs %g", got, want);
    }
}

/* The division-free reciprocal square root and ratio the shading is built
 * on: their stated bounds (fr_fixed.h), over the whole input range. */
static void test_rsqrt_and_ratio(void)
{
    double worst = 0, worst_t = 0;
    int i;
    for (i = 0; i < 300000; i++) {
        uint32_t x = (uint32_t)(((uint64_t)1 << 30) + rnd() % (((uint64_t)3) << 30));
        double want, err;
        if (i < 2) x = i == 0 ? (1u << 30) : 0xffffffffu;   /* the range's ends, scored too */
        want = 1073741824.0 / sqrt((double)x / 4294967296.0);
        err = fabs(fr_rsqrt32(x) - want) / want;
        CHECK(fr_rsqrt32(x) <= (1u << 31), "rsqrt32(%u) = %u above 2^31", x, fr_rsqrt32(x));
        if (err > worst) worst = err;
    }
    CHECK(worst < 1.0 / (1 << 28), "rsqrt32 relative error %.3g >= 2^-28", worst);
    for (i = 0; i < 300000; i++) {
        uint64_t den = (rnd() >> (rnd() % 63)) | 1u;
        uint64_t num = i % 10 == 0 ? den : (i % 10 == 1 ? 0 : (uint64_t)((double)(rnd() % 1000001) / 1e6 * (double)den));
        double want, err;
        if (num > den) num = den;
        want = (double)num / (double)den * 1073741824.0;
        err = fabs(fr_ratio_q30(num, den) - want) / 1073741824.0;
        if (err > worst_t) worst_t = err;
    }
    CHECK(worst_t <= 1.0 / (1 << 28), "ratio_q30 error %.3g > 2^-28", worst_t);
    printf("rsqrt32 worst relative error %.3g (2^%.1f), ratio_q30 worst error %.3g (2^%.1f)\n",
           worst, log2(worst), worst_t, log2(worst_t));
}

/* The word-wise shifts the M0 path uses instead of 64-bit shift calls agree
 * with the 64-bit expressions they replace, at every count. */
static void test_word_shifts(void)
{
    int i, n = 0;
    for (i = 0; i < 400000; i++) {
        unsigned sh = 1 + (unsigned)(rnd() % 32), e = (unsigned)(rnd() % 64);
        uint64_t x = rnd() >> (rnd() % 64);
        u128 want = ((u128)x + ((u128)1 << (sh - 1))) >> sh;
        CHECK(fr_top32(x, e) == (uint32_t)((x << e) >> 32), "top32(%llu, %u)",
              (unsigned long long)x, e);
        if (want >> 32) continue;   /* outside round_shr32's contract */
        n++;
        CHECK(fr_u64_rsr_up(x, sh) == (uint32_t)want, "round_shr32(%llu, %u) = %u, not %llu",
              (unsigned long long)x, sh, fr_u64_rsr_up(x, sh), (unsigned long long)want);
    }
    CHECK(n > 100000, "round_shr32 checked on %d values only", n);
    for (i = 0; i < 200000; i++) {   /* the products themselves (16-bit halves with FR_SLOW_WIDE_MUL) */
        uint32_t a = (uint32_t)rnd(), b = i % 5 == 0 ? 0xffffffffu : (uint32_t)rnd();
        int32_t sa = (int32_t)(a >> 1) - (int32_t)(b >> 1), sb = (int32_t)(b >> 1) - (int32_t)(rnd() >> 33);
        CHECK(fr_umul32(a, b) == (uint64_t)a * b, "umul32(%u, %u)", a, b);
        CHECK(fr_smul32((int32_t)(a >> 1) - (int32_t)(b >> 1), (int32_t)(b >> 1)) ==
              (int64_t)((int32_t)(a >> 1) - (int32_t)(b >> 1)) * (int32_t)(b >> 1), "smul32");
        /* both signs of both factors (the high word's corrections) */
        CHECK(fr_smul32(sa, sb) == (int64_t)sa * sb, "smul32(%d, %d)", (int)sa, (int)sb);
    }
    for (i = 0; i < 32; i++) {   /* ARMv6-M's FR_CLZ32: every top bit, with and without lower ones */
        uint32_t x = (uint32_t)1 << i;
        CHECK(fr_clz32_table(x) == 31u - (unsigned)i, "clz32_table(2^%d)", i);
        CHECK(fr_clz32_table(x | ((uint32_t)rnd() & (x - 1))) == 31u - (unsigned)i,
              "clz32_table below 2^%d", i + 1);
    }
    for (i = 0; i < 200000; i++) {
        uint32_t x = (uint32_t)(rnd() >> (rnd() % 64)) | 1u;
        CHECK(fr_clz32_table(x) == (unsigned)__builtin_clz(x), "clz32_table(%u)", x);
    }
    for (i = 0; i < 200000; i++) {
        int32_t a = (int32_t)(rnd() % ((uint64_t)FR_UNIT_ONE + 1));
        int32_t b = i % 7 == 0 ? FR_UNIT_ONE : (int32_t)(rnd() % ((uint64_t)FR_UNIT_ONE + 1));
        CHECK(fr_umul_q30((uint32_t)a, (uint32_t)b) == (uint32_t)fr_mul_q30(a, b),
              "umul_q30(%d, %d) differs from mul_q30", a, b);
    }
}

/* fr_recip_q30 over its whole domain and fr_dir_dot against double: the
 * bounds fr_fixed.h states (2^-29 relative, 2^-26 of 1.0). */
static void test_recip_and_dir(void)
{
    double worst_r = 0, worst_d = 0;
    int i;
    for (i = 0; i < 300000; i++) {
        uint32_t d = i == 0 ? 0x80000000u : (i == 1 ? 0xffffffffu : (uint32_t)(0x80000000u | (rnd() & 0x7fffffffu)));
        uint32_t r = fr_recip_q30(d);
        double want = 4294967296.0 / (double)d * 1073741824.0;
        double err = fabs((double)r - want) / want;
        CHECK(r > (1u << 30) - 1 && r <= (1u << 31), "recip_q30(%u) = %u outside (2^30, 2^31]", d, r);
        if (err > worst_r) worst_r = err;
    }
    CHECK(worst_r < 1.0 / (1 << 29), "recip_q30 relative error %.3g >= 2^-29", worst_r);
    {
        int64_t zero[3] = {0, 0, 0};
        fr_dir d;
        CHECK(!fr_dir3(zero, &d), "dir3 of the zero vector reports no direction");
    }
    for (i = 0; i < 200000; i++) {
        int64_t v[3];
        int32_t n[3];
        double len = 0, nl = 0, want = 0;
        fr_dir d;
        unsigned bits = 1 + (unsigned)(rnd() % 61);
        int k;
        for (k = 0; k < 3; k++) v[k] = rnd_signed(bits);
        if (!v[0] && !v[1] && !v[2]) continue;
        for (k = 0; k < 3; k++) n[k] = (int32_t)rnd_signed(31);
        for (k = 0; k < 3; k++) nl += (double)n[k] * n[k];
        nl = sqrt(nl);
        if (nl > 1073741824.0) for (k = 0; k < 3; k++) n[k] = (int32_t)(n[k] / nl * 1073741823.0);
        CHECK(fr_dir3(v, &d), "dir3 of a non-zero vector");
        for (k = 0; k < 3; k++) len += (double)v[k] * (double)v[k];
        len = sqrt(len);
        for (k = 0; k < 3; k++) want += (double)n[k] * ((double)v[k] / len);
        want = fabs(fr_dir_dot(&d, n) - want) / 1073741824.0;
        if (want > worst_d) worst_d = want;
    }
    CHECK(worst_d < 1.0 / (1 << 26), "dir_dot error %.3g >= 2^-26", worst_d);
    printf("recip_q30 worst relative error %.3g (2^%.1f), dir_dot worst error %.3g (2^%.1f)\n",
           worst_r, log2(worst_r), worst_d, log2(worst_d));
}

static void test_unit_and_pow(void)
{
    int i;
    int64_t zero[3] = {0, 0, 0};
    int32_t out[3];
    fr_unit3(zero, out);
    CHECK(out[0] == 0 && out[1] == 0 && out[2] == 0, "zero vector stays zero");
    for (i = 0; i < 100000; i++) {
        int64_t v[3];
        double len2 = 0, n2 = 0;
        int k;
        unsigned bits = 1 + (unsigned)(rnd() % 60);
        for (k = 0; k < 3; k++) v[k] = rnd_signed(bits);
        if (!v[0] && !v[1] && !v[2]) continue;
        fr_unit3(v, out);
        for (k = 0; k < 3; k++) len2 += (double)v[k] * (double)v[k];
        for (k = 0; k < 3; k++) {
            double want = (double)v[k] / sqrt(len2) * 1073741824.0;
            CHECK(fabs(out[k] - want) < 16.0, "unit3 comp %d: %d vs %.1f", k, out[k], want);
            n2 += (double)out[k] * out[k];
        }
        CHECK(fabs(sqrt(n2) / 1073741824.0 - 1.0) < 1e-7, "|unit3| = %.9f", sqrt(n2) / 1073741824.0);
    }
    for (i = 0; i < 20000; i++) {
        double x = (double)(rnd() % 1000001) / 1000000.0;
        uint32_t n = 1 + (uint32_t)(rnd() % 4096);
        int32_t got = fr_pow_q30((int32_t)(x * 1073741824.0), n);
        double want = pow((double)(int32_t)(x * 1073741824.0) / 1073741824.0, n);
        /* each of ~2*log2(n) rounded steps adds < 2^-30, amplified by <= n */
        CHECK(fabs(got / 1073741824.0 - want) < 2e-6, "pow(%g, %u) = %.9f vs %.9f", x, n,
              got / 1073741824.0, want);
    }
}

/* A known image: one flat sphere seen head-on covers exactly the pixels
 * whose ray passes within R of its centre. */
static fr_scene scene;
static fr_renderer renderer;
static uint8_t line[FR_DEVICE_LINE_BYTES];

static void base_scene(void)
{
    memset(&scene, 0, sizeof scene);
    scene.width = 21;
    scene.height = 21;
    scene.viewer[0] = 10 * FR_COORD_ONE;
    scene.viewer[1] = 10 * FR_COORD_ONE;
    scene.viewer[2] = 100 * FR_COORD_ONE;
    scene.background[0] = 7;
    scene.nlights = 1;
    scene.lights[0][2] = 1000 * FR_COORD_ONE;
    scene.shadow_bg = 1 << 15;
    scene.nspheres = 1;
    scene.spheres[0].center[0] = 10 * FR_COORD_ONE;
    scene.spheres[0].center[1] = 10 * FR_COORD_ONE;
    scene.spheres[0].center[2] = 0;
    scene.spheres[0].radius = 5 * FR_COORD_ONE;
    scene.spheres[0].color[0] = 200;
    scene.spheres[0].color[1] = 100;
    scene.spheres[0].color[2] = 50;
    scene.spheres[0].n = 1;
    scene.spheres[0].ka = 13107;  /* 0.2 */
    scene.spheres[0].kd = 52429;  /* 0.8 */
}

static void test_render_flat_disk(void)
{
    int i, j, err;
    base_scene();
    err = fr_render_begin(&renderer, &scene);
    CHECK(err == FR_OK, "begin: %d", err);
    for (j = 0; j < 21; j++) {
        err = fr_render_row(&renderer, (uint16_t)j, line);
        CHECK(err == FR_OK, "row: %d", err);
        for (i = 0; i < 21; i++) {
            /* the sphere sits on the plane, centred under the viewer: a pixel
             * is covered iff its ray meets the sphere; with the sphere's top
             * at z = 5 and the plane point inside for (i-10)^2+(j-10)^2 <= 25 */
            int inside = (i - 10) * (i - 10) + (j - 10) * (j - 10) <= 25;
            CHECK((line[3 * i] == 200) == inside, "pixel %d,%d = %d", i, j, line[3 * i]);
        }
    }
}

static void test_render_diffuse_center(void)
{
    int err;
    base_scene();
    scene.effects = FR_FX_DIFFUSE;
    scene.lights[0][0] = 10 * FR_COORD_ONE;
    scene.lights[0][1] = 10 * FR_COORD_ONE;
    err = fr_render_begin(&renderer, &scene);
    CHECK(err == FR_OK, "begin %d", err);
    err = fr_render_row(&renderer, 10, line);
    CHECK(err == FR_OK, "row %d", err);
    /* light straight above the top of the sphere: fctr = 1, so
     * 255*Cp = (0.2 + 0.8) * colour, up to the Q.16 rounding of ka and kd */
    CHECK(line[30] == 200 && line[31] == 100 && line[32] == 50, "centre = %d %d %d",
          line[30], line[31], line[32]);
    CHECK(line[0] == 7, "background = %d", line[0]);
}

static void test_scene_check(void)
{
    const char *bad = 0;
    int idx = 0, err;
    base_scene();
    scene.spheres[0].radius = 0;
    err = fr_scene_check(&scene, &bad, &idx);
    CHECK(err == FR_ERR_RANGE && strcmp(bad, "spheres.radius") == 0 && idx == 0,
          "radius 0: %d %s %d", err, bad, idx);
    base_scene();
    scene.effects = FR_FX_SHADOWS;
    err = fr_scene_check(&scene, &bad, &idx);
    CHECK(err == FR_ERR_INVAL, "shadows without diffuse: %d", err);
    base_scene();
    scene.viewer[2] = 0;
    CHECK(fr_render_begin(&renderer, &scene) == FR_ERR_RANGE, "viewer z = 0");
    base_scene();
    scene.spheres[0].center[0] = FR_COORD_MAX + 1;
    CHECK(fr_scene_check(&scene, &bad, &idx) == FR_ERR_RANGE, "coordinate beyond range");
}

/* --- golden vectors ---------------------------------------------------------- */

static size_t unhex(const char *s, uint8_t *out, size_t cap)
{
    size_t n = 0;
    if (strcmp(s, "-") == 0) return 0;
    while (s[0] && s[1] && n < cap) {
        unsigned v;
        sscanf(s, "%2x", &v);
        out[n++] = (uint8_t)v;
        s += 2;
    }
    return n;
}

typedef struct {
    uint8_t buf[70000];
    size_t len;
} mem_sink;

static int sink_write(void *ctx, const uint8_t *p, size_t n)
{
    mem_sink *m = ctx;
    if (m->len + n > sizeof m->buf) return FR_ERR_IO;
    memcpy(m->buf + m->len, p, n);
    m->len += n;
    return 0;
}

static char name[64], hex1[140000], hex2[140000];
static uint8_t payload[70000], frame[70000], work[70000];

static void test_frame_vectors(const char *dir)
{
    char path[512];
    FILE *f;
    int count = 0;
    snprintf(path, sizeof path, "%s/frames.txt", dir);
    f = fopen(path, "r");
    CHECK(f != NULL, "cannot open %s", path);
    if (!f) return;
    while (fscanf(f, "%63s %139999s %139999s", name, hex1, hex2) == 3) {
        size_t np = unhex(hex1, payload, sizeof payload);
        size_t nf = unhex(hex2, frame, sizeof frame);
        static mem_sink sink;
        fr_cobs_tx tx;
        fr_cobs_rx rx;
        uint8_t crc[4];
        size_t i;
        int got = 0, err;
        count++;
        /* encode: payload + crc through the streaming encoder */
        sink.len = 0;
        fr_put_u32(crc, FR_CRC32_FINAL(fr_crc32_update(FR_CRC32_INIT, payload, np)));
        fr_cobs_tx_begin(&tx, sink_write, &sink);
        fr_cobs_tx_bytes(&tx, payload, np);
        fr_cobs_tx_bytes(&tx, crc, 4);
        err = fr_cobs_tx_end(&tx);
        CHECK(err == 0 && sink.len == nf && memcmp(sink.buf, frame, nf) == 0,
              "%s: encoded frame differs from the vector", name);
        /* the device's encoder, from spans: the payload cut at each point (at
         * most 300 of them), its second part marked as in ROM, then the crc */
        {
            size_t cut, step = np / 300 + 1;
            for (cut = 0; cut <= np; cut += step) {
                fr_slice sp[3];
                sp[0].p = payload;
                sp[0].n = cut;
                sp[0].rom = false;
                sp[1].p = payload + cut;
                sp[1].n = np - cut;
                sp[1].rom = true;
                sp[2].p = crc;
                sp[2].n = 4;
                sp[2].rom = false;
                sink.len = 0;
                err = fr_cobs_send(sink_write, &sink, sp, 3);
                CHECK(err == 0 && sink.len == nf && memcmp(sink.buf, frame, nf) == 0,
                      "%s: span-encoded frame (cut at %zu) differs from the vector", name, cut);
            }
        }
        /* decode: byte by byte through the receiver */
        fr_cobs_rx_init(&rx, work, sizeof work);
        for (i = 0; i < nf; i++) {
            int r = fr_cobs_rx_byte(&rx, frame[i]);
            if (r != 0) got = r;
        }
        CHECK(got == (int)np + 4 && memcmp(work, payload, np) == 0 &&
              memcmp(work + np, crc, 4) == 0, "%s: decoded payload differs (%d)", name, got);
    }
    fclose(f);
    CHECK(count >= 5, "only %d frame vectors", count);
}

static void test_scene_vectors(const char *dir)
{
    char path[512];
    FILE *f;
    int expect, count = 0;
    snprintf(path, sizeof path, "%s/scenes.txt", dir);
    f = fopen(path, "r");
    CHECK(f != NULL, "cannot open %s", path);
    if (!f) return;
    while (fscanf(f, "%63s %d %139999s %139999s", name, &expect, hex1, hex2) == 4) {
        size_t nh = unhex(hex1, payload, sizeof payload);
        size_t ns = unhex(hex2, frame, sizeof frame);
        const char *bad = "";
        uint16_t received = 0;
        int err;
        count++;
        memset(&scene, 0xA5, sizeof scene);
        err = fr_scene_decode_header(&scene, payload, nh, &bad);
        if (err == FR_OK && ns) err = fr_scene_decode_spheres(&scene, &received, frame, ns, &bad);
        if (err == FR_OK) err = fr_scene_check(&scene, &bad, NULL);
        CHECK(err == expect, "%s: decode+check gave %d (%s), vector says %d", name, err, bad, expect);
        CHECK(received == scene.nspheres || err != FR_OK, "%s: %u of %u spheres", name,
              received, scene.nspheres);
        /* and a byte short of each is refused, never read past */
        if (nh > 0) {
            err = fr_scene_decode_header(&scene, payload, nh - 1, &bad);
            CHECK(err == FR_ERR_INVAL, "%s: short header accepted (%d)", name, err);
        }
    }
    fclose(f);
    CHECK(count >= 3, "only %d scene vectors", count);
}

/* COBS from spans on every short pattern of zero and non-zero bytes, and on
 * long runs around the 254-byte block: decodes to the input, and matches the
 * streaming encoder byte for byte (canonical). A failing write stops it. */
static void test_cobs_send(void)
{
    static mem_sink a, b;
    static uint8_t in[1200], dec[1400];
    size_t lens[] = {1, 2, 253, 254, 255, 256, 508, 509, 510, 1000};
    size_t li, i;
    unsigned pat;
    for (pat = 0; pat < (1u << 10); pat++) {
        for (li = 0; li < 3; li++) {
            size_t n = li == 0 ? 10 : (li == 1 ? 9 : 5);
            fr_slice sp[2];
            fr_cobs_tx tx;
            int n2;
            for (i = 0; i < n; i++) in[i] = (pat >> i) & 1u ? (uint8_t)(i + 1) : 0;
            sp[0].p = in;
            sp[0].n = n / 2;
            sp[0].rom = false;
            sp[1].p = in + n / 2;
            sp[1].n = n - n / 2;
            sp[1].rom = (pat & 1u) != 0;
            a.len = b.len = 0;
            CHECK(fr_cobs_send(sink_write, &a, sp, 2) == 0, "send");
            fr_cobs_tx_begin(&tx, sink_write, &b);
            fr_cobs_tx_bytes(&tx, in, n);
            CHECK(fr_cobs_tx_end(&tx) == 0, "tx");
            CHECK(a.len == b.len && memcmp(a.buf, b.buf, a.len) == 0,
                  "pattern %#x/%zu: the span encoder differs from the streaming one", pat, n);
            memcpy(dec, a.buf, a.len);
            n2 = fr_cobs_decode(dec, a.len - 1);
            CHECK(n2 == (int)n && memcmp(dec, in, n) == 0 && a.buf[a.len - 1] == 0,
                  "pattern %#x: decodes back", pat);
        }
    }
    for (li = 0; li < sizeof lens / sizeof lens[0]; li++) {
        size_t n = lens[li], z;
        for (z = 0; z < 4; z++) {
            fr_slice sp;
            fr_cobs_tx tx;
            for (i = 0; i < n; i++) in[i] = (uint8_t)(1 + i % 200);
            if (z == 1) in[n - 1] = 0;          /* a zero last */
            if (z == 2 && n > 254) in[254] = 0; /* a zero right after a full block */
            if (z == 3) in[0] = 0;
            sp.p = in;
            sp.n = n;
            sp.rom = false;
            a.len = b.len = 0;
            CHECK(fr_cobs_send(sink_write, &a, &sp, 1) == 0, "send");
            fr_cobs_tx_begin(&tx, sink_write, &b);
            fr_cobs_tx_bytes(&tx, in, n);
            CHECK(fr_cobs_tx_end(&tx) == 0, "tx");
            CHECK(a.len == b.len && memcmp(a.buf, b.buf, a.len) == 0,
                  "run of %zu (case %zu): the span encoder differs from the streaming one", n, z);
        }
    }
    {
        /* a full sink: the write error comes back */
        fr_slice sp;
        a.len = sizeof a.buf - 3;
        sp.p = in;
        sp.n = 100;
        sp.rom = false;
        CHECK(fr_cobs_send(sink_write, &a, &sp, 1) == FR_ERR_IO, "write error returned");
    }
}

/* RLE as the protocol defines it, written plainly (not in place), to check
 * the device's in-place coder against */
static size_t rle_reference(const uint8_t *px, size_t n, size_t bpp, uint8_t *out)
{
    size_t i = 0, o = 0;
    while (i < n) {
        size_t j = i + 1;
        while (j < n && j - i < 128 && memcmp(px + i * bpp, px + j * bpp, bpp) == 0) j++;
        if (j - i >= 2) {
            out[o++] = (uint8_t)(0x80 | (j - i - 1));
            memcpy(out + o, px + i * bpp, bpp);
            o += bpp;
            i = j;
            continue;
        }
        j = i + 1;
        while (j < n && j - i < 128 &&
               !(j + 1 < n && memcmp(px + j * bpp, px + (j + 1) * bpp, bpp) == 0)) j++;
        out[o++] = (uint8_t)(j - i - 1);
        memcpy(out + o, px + i * bpp, (j - i) * bpp);
        o += (j - i) * bpp;
        i = j;
    }
    return o;
}

/* In-place RLE: the same code as the reference, on lines of distinct pixels
 * (long literals, cut at 128), runs, alternations and random mixes, for
 * widths around the 128-pixel packet limit, in a buffer of exactly
 * FR_RLE_SLACK + bpp * width bytes (ASan sees any write past it). */
static void test_rle_in_place(void)
{
    static uint8_t px[3 * 1100], want[3 * 1100 + 16];
    uint16_t widths[] = {1, 2, 3, 64, 127, 128, 129, 255, 256, 257, 300, 1024};
    size_t wi, bpp, kind;
    for (wi = 0; wi < sizeof widths / sizeof widths[0]; wi++) {
        uint16_t w = widths[wi];
        for (bpp = 2; bpp <= 3; bpp++) {
            for (kind = 0; kind < 6; kind++) {
                size_t i, k, nw, ng, slack = FR_RLE_SLACK(w);
                uint8_t *buf = malloc(slack + bpp * w);
                for (i = 0; i < w; i++) {
                    uint32_t v;
                    switch (kind) {
                    case 0: v = (uint32_t)i; break;                       /* all distinct */
                    case 1: v = 7; break;                                  /* one run */
                    case 2: v = (uint32_t)(i / 2); break;                  /* pairs */
                    case 3: v = (uint32_t)((i % 3) == 2 ? i : i / 3 * 3); break; /* pair, single */
                    case 4: v = (uint32_t)(i < 128 || (i >= 130 && i < 258) ? i : 0); break;
                    default: v = (uint32_t)(rnd() % 3); break;             /* random mix */
                    }
                    for (k = 0; k < bpp; k++) px[i * bpp + k] = (uint8_t)(v >> (8 * k));
                }
                nw = rle_reference(px, w, bpp, want);
                CHECK(nw <= slack + bpp * w, "width %u: reference code %zu bytes", w, nw);
                memcpy(buf + slack, px, bpp * w);
                ng = fr_pixels_rle(buf, w, (size_t)bpp);
                CHECK(ng == nw && memcmp(buf, want, nw) == 0,
                      "width %u bpp %zu kind %zu: in-place RLE differs (%zu vs %zu bytes)",
                      w, bpp, kind, ng, nw);
                free(buf);
            }
        }
    }
}

/* The device's coder on the golden vectors (tests/vectors/rle.txt, written by
 * tools/make_vectors.py from docs/protocol.md's words): runs of 1, 2, 127, 128,
 * 129 and more, literals of 128 and 129, and a line mixing them. */
static void test_rle_vectors(const char *dir)
{
    char path[512];
    FILE *f;
    unsigned bpp, width;
    int count = 0;
    snprintf(path, sizeof path, "%s/rle.txt", dir);
    f = fopen(path, "r");
    CHECK(f != NULL, "cannot open %s", path);
    if (!f) return;
    while (fscanf(f, "%63s %u %u %139999s %139999s", name, &bpp, &width, hex1, hex2) == 5) {
        size_t slack = FR_RLE_SLACK(width);
        size_t np = unhex(hex1, work + slack, sizeof work - slack);
        size_t nc = unhex(hex2, frame, sizeof frame);
        size_t ng;
        count++;
        CHECK(np == (size_t)bpp * width, "%s: %zu pixel bytes for width %u", name, np, width);
        ng = fr_pixels_rle(work, (uint16_t)width, bpp);
        CHECK(ng == nc && memcmp(work, frame, nc) == 0,
              "%s: the device's RLE differs from the vector (%zu vs %zu bytes)", name, ng, nc);
    }
    fclose(f);
    CHECK(count >= 20, "only %d RLE vectors", count);
}

/* The device loop, driven through a memory port: HELLO_REQ gets HELLO, a bad
 * CRC is dropped, an unknown type gets ERROR. */
static mem_sink dev_out;
static uint64_t fake_ticks(void *ctx) { (void)ctx; return 42; }
static int no_getc(void *ctx) { (void)ctx; return -1; }

/* a memory port: nothing to read, output into dev_out, ticks constant */
static void test_port(fr_port *port)
{
    port->getc = no_getc;
    port->write = sink_write;
    port->ticks = fake_ticks;
    port->board = "test";
    port->tick_unit = "fake";
    port->ctx = &dev_out;
}

static void send_to(fr_device *d, uint8_t type, const uint8_t *body, size_t n, int corrupt)
{
    static mem_sink enc;
    fr_cobs_tx tx;
    uint8_t head[2], crc[4];
    size_t i;
    head[0] = type;
    head[1] = 0;
    enc.len = 0;
    fr_put_u32(crc, FR_CRC32_FINAL(fr_crc32_update(fr_crc32_update(FR_CRC32_INIT, head, 2), body, n)));
    crc[0] ^= (uint8_t)corrupt;
    fr_cobs_tx_begin(&tx, sink_write, &enc);
    fr_cobs_tx_bytes(&tx, head, 2);
    fr_cobs_tx_bytes(&tx, body, n);
    fr_cobs_tx_bytes(&tx, crc, 4);
    if (fr_cobs_tx_end(&tx) != 0) return;
    for (i = 0; i < enc.len; i++) {
        int r = fr_device_feed(d, enc.buf[i]);
        (void)r;   /* outcomes are checked through what the device sent */
    }
}

/* the device on the tests' buffers; every buffer is checked at init */
static void device_init(fr_device *d, const fr_port *port, uint8_t *rx, size_t rx_size)
{
    fr_device_config cfg = FR_DEVICE_CONFIG(port, line, line, &scene, &renderer, NULL);
    cfg.rx_buf = rx;
    cfg.rx_size = rx_size;
    CHECK(fr_device_init(d, &cfg) == FR_OK, "device init");
    cfg.line_size = sizeof line - 1;
    CHECK(fr_device_init(d, &cfg) == FR_ERR_INVAL, "a line buffer short of FR_DEVICE_LINE_BYTES");
    cfg.line_size = sizeof line;
    cfg.rx_size = 16;
    CHECK(fr_device_init(d, &cfg) == FR_ERR_INVAL, "a receive buffer too small for a frame");
    cfg.rx_size = rx_size;
    cfg.renderer = NULL;
    CHECK(fr_device_init(d, &cfg) == FR_ERR_INVAL, "no renderer");
    cfg.renderer = &renderer;
    CHECK(fr_device_init(d, &cfg) == FR_OK, "device init again");
}

static void test_device_loop(void)
{
    static uint8_t rx[FR_RX_MAX];
    static fr_device dev;
    fr_port port;
    int n;
    test_port(&port);
    device_init(&dev, &port, rx, sizeof rx);
    dev_out.len = 0;
    send_to(&dev, FR_MSG_HELLO_REQ, NULL, 0, 0);
    CHECK(dev_out.len > 20 && dev_out.buf[dev_out.len - 1] == 0, "HELLO frame out (%zu)", dev_out.len);
    memcpy(work, dev_out.buf, dev_out.len);
    n = fr_cobs_decode(work, dev_out.len - 1);
    CHECK(n > 0 && work[0] == FR_MSG_HELLO && work[2] == FR_PROTO_VERSION, "HELLO content");
    dev_out.len = 0;
    send_to(&dev, FR_MSG_HELLO_REQ, NULL, 0, 0x40);
    CHECK(dev_out.len == 0, "a frame with a bad CRC is dropped (%zu bytes out)", dev_out.len);
    send_to(&dev, 0x55, NULL, 0, 0);
    memcpy(work, dev_out.buf, dev_out.len);
    n = fr_cobs_decode(work, dev_out.len ? dev_out.len - 1 : 0);
    CHECK(n > 0 && work[0] == FR_MSG_ERROR, "unknown type answered with ERROR");
    dev_out.len = 0;
    {
        uint8_t req[7] = {0, 0, 1, 0, FR_PIX_RGB888, FR_COMP_NONE, 4};
        send_to(&dev, FR_MSG_RENDER, req, 7, 0);
        memcpy(work, dev_out.buf, dev_out.len);
        n = fr_cobs_decode(work, dev_out.len ? dev_out.len - 1 : 0);
        CHECK(n > 0 && work[0] == FR_MSG_ERROR && (int16_t)fr_get_u16(work + 2) == FR_ERR_NOSCENE,
              "render without a scene is refused");
    }
}

/* Flow control: with a window of 3 and no CREDIT ever arriving (getc fails
 * when the device waits for one), exactly 3 LINE frames leave the device. */
static void test_device_credit(void)
{
    static uint8_t rx[FR_RX_MAX];
    static fr_device dev;
    fr_port port;
    uint8_t req[7] = {2, 0, 10, 0, FR_PIX_RGB565, FR_COMP_RLE, 3};
    size_t i, start = 0;
    int lines = 0, other = 0;
    test_port(&port);
    device_init(&dev, &port, rx, sizeof rx);
    base_scene();
    CHECK(fr_render_begin(&renderer, &scene) == FR_OK, "scene for the credit test");
    dev.ready = true;
    dev_out.len = 0;
    send_to(&dev, FR_MSG_RENDER, req, 7, 0);
    for (i = 0; i < dev_out.len; i++) {
        if (dev_out.buf[i] != 0) continue;
        memcpy(work, dev_out.buf + start, i - start);
        if (fr_cobs_decode(work, i - start) > 0 && work[0] == FR_MSG_LINE &&
            fr_get_u16(work + 2) == 2 + lines && work[4] == FR_PIX_RGB565 &&
            work[5] == FR_COMP_RLE)
            lines++;
        else
            other++;
        start = i + 1;
    }
    CHECK(lines == 3 && other == 0, "window 3 without credit: %d lines, %d other frames",
          lines, other);
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : "tests/vectors";
    test_wide();
    test_isqrt();
    test_rsqrt_and_ratio();
    test_word_shifts();
    test_recip_and_dir();
    test_unit_and_pow();
    test_render_flat_disk();
    test_render_diffuse_center();
    test_scene_check();
    test_frame_vectors(dir);
    test_cobs_send();
    test_rle_vectors(dir);
    test_rle_in_place();
    test_device_credit();
    test_scene_vectors(dir);
    test_device_loop();
    printf("%d passed, %d failed\n", checks - failures, failures);
    return failures ? 1 : 0;
}
