/* fuzz_frames.c - the device's frame decoder and protocol loop, fed raw bytes
 * from the link: garbage, truncated and over-long frames, frames with right
 * CRCs (from the corpus) and renders interrupted anywhere.
 *
 * Invariants (docs/protocol.md): nothing reads or writes past a buffer (ASan);
 * no undefined behaviour (UBSan); every frame the device sends is intact; and
 * after any input, a delimiter and a HELLO_REQ get a HELLO: it always resyncs. */
#include "fuzz_check.h"

static uint8_t rx[FR_RX_MAX];
static uint8_t line[FR_DEVICE_LINE_BYTES];
static fr_scene scene;
static fr_renderer renderer;
static fr_device dev;
static fuzz_port io;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fr_port port = {fuzz_getc, fuzz_write, fuzz_ticks, "fuzz", "none", &io};
    int err = 0;
    memset(&io, 0, sizeof io);
    io.in = data;
    io.in_len = size;
    FUZZ_DEVICE_INIT(&dev, &port, rx, line, &scene, &renderer, fuzz_poll);
    /* the device reads the input both here and, while it waits for credit,
     * through getc: exactly as on a link */
    while (io.in_pos < io.in_len && err != FR_ERR_IO)
        err = fr_device_feed(&dev, io.in[io.in_pos++]);
    io.in_len = io.in_pos = 0;   /* from now on the host is silent */
    err = fr_device_feed(&dev, 0);   /* ends whatever frame the input left open */
    (void)err;
    io.frames = 0;
    (void)fuzz_send(&dev, FR_MSG_HELLO_REQ, 1, NULL, 0);
    FUZZ_REQUIRE(io.frames >= 1 && io.last[0] == FR_MSG_HELLO, "no HELLO after resync");
    return 0;
}
