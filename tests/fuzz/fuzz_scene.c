/* fuzz_scene.c - the device's scene decoder and checks, reached through the
 * real protocol loop: the input is a SCENE_HEADER body (its first byte gives
 * the length) and then sphere records, sent as correctly framed requests so
 * the fuzzer spends its time on the values, then a RENDER of a few rows.
 *
 * Invariants (docs/protocol.md): no out-of-bounds access or UB; a scene beyond
 * the compiled limits (spheres, width, lights) is refused with an ERROR frame;
 * the device never renders a scene it has not fully accepted; every LINE it
 * sends has exactly `width` pixels. */
#include "fuzz_check.h"
#include "../../firmware/proto/fr_pixels.h"

static uint8_t rx[FR_RX_MAX];
static uint8_t line[FR_DEVICE_LINE_BYTES];
static fr_scene scene;
static fr_renderer renderer;
static fr_device dev;
static fuzz_port io;

/* pixels in an RLE line body, or -1 when the packets are malformed */
static long rle_pixels(const uint8_t *p, size_t n, size_t bpp)
{
    size_t pos = 0;
    long px = 0;
    while (pos < n) {
        uint8_t h = p[pos++];
        size_t take = h & 0x80 ? bpp : ((size_t)h + 1) * bpp;
        if (take > n - pos) return -1;
        pos += take;
        px += (h & 0x7F) + 1;
    }
    return px;
}

static void check_line(const uint8_t *f, int n)
{
    size_t bpp, len;
    if (f[0] != FR_MSG_LINE) return;
    FUZZ_REQUIRE(n >= FR_FRAME_OVERHEAD + 4, "LINE too short");
    bpp = f[4] == FR_PIX_RGB565 ? 2 : 3;
    len = (size_t)n - FR_FRAME_OVERHEAD - 4;
    if (f[5] == FR_COMP_RLE)
        FUZZ_REQUIRE(rle_pixels(f + 6, len, bpp) == (long)scene.width, "RLE line != width");
    else
        FUZZ_REQUIRE(len == bpp * scene.width, "raw line != width");
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fr_port port = {fuzz_getc, fuzz_write, fuzz_ticks, "fuzz", "none", &io};
    size_t hlen, pos, chunk;
    uint8_t body[FR_RX_MAX];
    uint16_t first = 0, width, nspheres;
    bool refused = false;
    if (size < 1) return 0;
    memset(&io, 0, sizeof io);
    io.on_frame = check_line;
    FUZZ_DEVICE_INIT(&dev, &port, rx, line, &scene, &renderer, fuzz_poll);
    /* every frame the device says it takes must be taken (found by this fuzzer:
     * rx_max once ignored the COBS overhead) */
    hlen = data[0];
    if (hlen > size - 1 || hlen + FR_FRAME_OVERHEAD > fr_device_rx_max(&dev)) return 0;
    (void)fuzz_send(&dev, FR_MSG_SCENE_HEADER, 0, data + 1, hlen);
    FUZZ_REQUIRE(io.frames == 1, "one answer to SCENE_HEADER");
    width = hlen >= 4 ? fr_get_u16(data + 1) : 0;
    nspheres = hlen >= 33 ? fr_get_u16(data + 1 + 31) : 0;
    if (hlen >= 33 && (nspheres > FR_MAX_SPHERES || data[1 + 30] > FR_MAX_LIGHTS))
        FUZZ_REQUIRE(io.last[0] == FR_MSG_ERROR, "a scene beyond the limits was not refused");
    refused = io.last[0] == FR_MSG_ERROR;
    chunk = ((fr_device_rx_max(&dev) - FR_FRAME_OVERHEAD - 2) / FR_SPHERE_BYTES) *
            FR_SPHERE_BYTES;
    for (pos = 1 + hlen; !refused && pos < size && first < nspheres; pos += chunk) {
        size_t n = size - pos < chunk ? size - pos : chunk;
        fr_put_u16(body, first);
        memcpy(body + 2, data + pos, n);
        io.frames = 0;
        (void)fuzz_send(&dev, FR_MSG_SCENE_SPHERES, 1, body, n + 2);
        FUZZ_REQUIRE(io.frames == 1, "one answer to SCENE_SPHERES");
        refused = io.last[0] == FR_MSG_ERROR;
        first = (uint16_t)(first + n / FR_SPHERE_BYTES);
    }
    if (dev.ready)
        FUZZ_REQUIRE(width >= 1 && width <= FR_MAX_WIDTH && !refused,
                     "the device accepted a scene beyond its limits");
    {
        /* a few rows in every format; the device must refuse if not ready */
        uint8_t req[7] = {0, 0, 3, 0, FR_PIX_RGB565, FR_COMP_RLE, 8};
        bool ready = dev.ready;
        unsigned k;
        if (ready && scene.height < 3) req[2] = (uint8_t)scene.height;
        for (k = 0; k < 2; k++) {
            req[4] = k ? FR_PIX_RGB888 : FR_PIX_RGB565;
            req[5] = k ? FR_COMP_NONE : FR_COMP_RLE;
            io.frames = 0;
            io.last_len = 0;
            (void)fuzz_send(&dev, FR_MSG_RENDER, (uint8_t)(2 + k), req, sizeof req);
            if (!ready) {
                FUZZ_REQUIRE(io.frames == 1 && io.last[0] == FR_MSG_ERROR,
                             "render without a complete scene was not refused");
            } else {
                FUZZ_REQUIRE(io.frames >= 1, "a render said nothing");
                FUZZ_REQUIRE(io.last[0] == FR_MSG_DONE || io.last[0] == FR_MSG_ERROR,
                             "a render did not end with DONE or ERROR");
            }
        }
    }
    return 0;
}
