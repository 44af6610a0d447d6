/* simavr_uno.c - a simulated Arduino Uno: simavr's cycle-accurate ATmega328P
 * running the very ELF that avrdude would flash, its USART0 bridged to a
 * pseudo-terminal that the host opens with pyserial.
 *
 *     simavr-uno [--stats FILE] [--profile FILE] [--wire] [--timing FILE] [--mcu atmega328p]
 *                [--freq 16000000] fixray.elf
 *
 * prints "fixray-simavr: pty /dev/pts/N", holds the AVR in reset until a host
 * opens that pty (as a real Uno resets when its port is opened), and runs
 * until SIGTERM/SIGINT or the AVR stops. With --stats it then writes one JSON line: the cycles simulated
 * and the lowest stack pointer seen, which is how tests/test_uno.py measures
 * the firmware's stack (the firmware itself has no spare RAM to report it):
 * overall (min_sp), outside interrupts (main_min_sp) and the deepest an
 * interrupt went below its entry (isr_depth), so that the worst case does not
 * depend on when the interrupts happened to come.
 * With --profile it also writes, per instruction address that ran, the
 * cycles spent there ("ADDR CYCLES" lines, byte addresses in hex): a flat
 * profile that tools/uno_profile.py sums per function.
 *
 * The USART is reached through libsimavr's IRQs: UART_IRQ_OUTPUT hands us each
 * byte the firmware transmits (at the baud rate it programmed: simavr delays
 * UDRE by one character time); bytes for the firmware go in with
 * UART_IRQ_INPUT only while the USART's input FIFO signals XON, so a byte is
 * never pushed into a full FIFO and lost.
 *
 * With --wire the host's bytes arrive as over a real Uno's USB bridge instead:
 * one per character time at the programmed baud rate, with no flow control,
 * and a byte that completes while the USART already holds two unread ones is
 * lost (a data overrun, as on the ATmega328P's two-byte receive buffer); the
 * stats count them ("overruns").
 *
 * With --timing every byte is logged with the simulated cycle it crossed the
 * USART at: "i CYCLE HEX" when a byte from the host reaches it (with --wire,
 * when its last bit has arrived), "o CYCLE HEX" when the firmware writes one
 * to UDR (it is on the wire for the next cycles_per_byte: the last line,
 * "cpb N"), so tools/uno_report.py can time a frame as a user on a real link
 * waits for it: from the request's first bit to the last bit of the answer. */
#define _XOPEN_SOURCE 700
#define _DEFAULT_SOURCE
#define _GNU_SOURCE   /* ppoll */
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <sim_avr.h>
#include <sim_elf.h>
#include <sim_irq.h>
#include <avr_uart.h>

/* Instructions simulated between two looks at the pty: often enough that a
 * reply is on its way within microseconds of wall time, rare enough that the
 * poll() costs nothing next to the simulation. */
#define RUN_SLICE 4096

typedef struct {
    int fd;                     /* pty master */
    uint8_t in[4096];           /* from the host, not yet accepted by the USART */
    size_t in_len, in_pos;
    uint8_t out[4096];          /* from the firmware, not yet written to the pty */
    size_t out_len;
    int xon;                    /* the USART's input FIFO has room */
    avr_irq_t *uart_in;
    int wire;                   /* --wire: paced, no flow control, overruns lose bytes */
    int wire_busy;              /* a byte is on the wire (its timer is registered) */
    avr_uart_t *uart;
    unsigned long overruns;
    FILE *timing;               /* --timing: the byte log, or NULL */
    avr_t *avr;
} bridge;

static volatile sig_atomic_t stop_requested;
static bridge *the_bridge;   /* for the sleep callback, which gets no context */
static uint32_t clock_hz;

static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

static void flush_out(bridge *b)
{
    size_t done = 0;
    while (done < b->out_len) {
        ssize_t w = write(b->fd, b->out + done, b->out_len - done);
        if (w > 0) {
            done += (size_t)w;
        } else if (w < 0 && errno == EAGAIN) {
            struct pollfd p;   /* the host is slow to read: wait for it, the */
            p.fd = b->fd;      /* firmware would be waiting on its UART too   */
            p.events = POLLOUT;
            if (poll(&p, 1, 100) < 0 && errno != EINTR) break;
            if (stop_requested) break;
        } else if (w < 0 && errno == EINTR) {
            if (stop_requested) break;
        } else {
            break;             /* EIO: nobody has the pty open; drop, as a wire would */
        }
    }
    b->out_len = 0;
}

static void uart_output(struct avr_irq_t *irq, uint32_t value, void *param)
{
    bridge *b = param;
    (void)irq;
    if (b->timing) fprintf(b->timing, "o %llu %02x\n", (unsigned long long)b->avr->cycle, value & 0xffu);
    if (b->out_len == sizeof b->out) flush_out(b);
    b->out[b->out_len++] = (uint8_t)value;
}

static void uart_xon(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    (void)value;
    ((bridge *)param)->xon = 1;
}

static void uart_xoff(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    (void)value;
    ((bridge *)param)->xon = 0;
}

/* --wire: the byte on the wire completes; the next one starts */
static avr_cycle_count_t wire_byte(avr_t *avr, avr_cycle_count_t when, void *param)
{
    bridge *b = param;
    unsigned held;
    (void)avr;
    if (b->in_pos >= b->in_len) {
        b->wire_busy = 0;
        return 0;
    }
    /* unread bytes in the USART: simavr's input FIFO (64 deep) stands for the
     * chip's two-byte buffer */
    held = ((unsigned)b->uart->input.write + uart_fifo_fifo_size - b->uart->input.read) &
           (uart_fifo_fifo_size - 1);
    if (held >= 2) {
        b->overruns++;
    } else {
        if (b->timing) fprintf(b->timing, "i %llu %02x\n", (unsigned long long)when, b->in[b->in_pos]);
        avr_raise_irq(b->uart_in, b->in[b->in_pos]);
    }
    b->in_pos++;
    return when + b->uart->cycles_per_byte;
}

/* Reads what the host sent and feeds the USART while it says XON; raising
 * UART_IRQ_INPUT may itself signal XOFF, which stops the loop. With --wire
 * the bytes go out one character time apart instead (wire_byte). */
static void service_input(bridge *b, avr_t *avr)
{
    if (b->in_pos == b->in_len) {
        ssize_t n = read(b->fd, b->in, sizeof b->in);
        b->in_pos = 0;
        b->in_len = n > 0 ? (size_t)n : 0;
    }
    if (b->wire) {
        if (!b->wire_busy && b->in_pos < b->in_len) {
            b->wire_busy = 1;
            avr_cycle_timer_register(avr, b->uart->cycles_per_byte ? b->uart->cycles_per_byte : 1,
                                     wire_byte, b);
        }
        return;
    }
    while (b->xon && b->in_pos < b->in_len) {
        if (b->timing) fprintf(b->timing, "i %llu %02x\n", (unsigned long long)avr->cycle, b->in[b->in_pos]);
        avr_raise_irq(b->uart_in, b->in[b->in_pos++]);
    }
}

/* simavr calls this when the firmware sleeps (waiting for a byte) for
 * how_long cycles until its next timer event; its own version usleeps to
 * keep pace with real time. Here the wait ends as soon as the host sends,
 * so an idle Uno costs no CPU and answers without delay. The simulated
 * clock leaps forward either way; only render cycles are reported. */
static void sleep_until_input(avr_t *avr, avr_cycle_count_t how_long)
{
    struct pollfd p;
    struct timespec ts;
    unsigned long long ns = how_long * 1000000000ull / clock_hz;
    (void)avr;
    if (the_bridge->in_pos < the_bridge->in_len) return;   /* bytes wait for XON or the wire */
    p.fd = the_bridge->fd;
    p.events = POLLIN;
    ts.tv_sec = (time_t)(ns / 1000000000ull);
    ts.tv_nsec = (long)(ns % 1000000000ull);
    ppoll(&p, 1, &ts, NULL);
}

/* The USART's character time from its registers, as the chip has it:
 * (UBRR + 1) * (U2X ? 8 : 16) cycles a bit, start + data + parity + stop bits.
 * simavr 1.6 computes it only when UBRR is written (so a U2X set afterwards,
 * as the firmware does, runs the link at half its speed) and always counts a
 * parity bit; the harness recomputes it whenever the registers change, so
 * bytes leave and arrive at the rate a real Uno's do. */
static void fix_char_time(avr_t *avr, avr_uart_t *u)
{
    static const int databits[8] = { 5, 6, 7, 8, 8, 8, 8, 9 };
    uint32_t ubrr = (uint32_t)avr_regbit_get(avr, u->ubrrl) | ((uint32_t)avr_regbit_get(avr, u->ubrrh) << 8);
    uint32_t bits = 1u + (uint32_t)databits[avr_regbit_get(avr, u->ucsz) | (avr_regbit_get(avr, u->ucsz2) << 2)] +
                    ((avr->data[u->usbs.reg] & 0x20u) ? 1u : 0u) /* UPMn1: parity on */ +
                    1u + (uint32_t)avr_regbit_get(avr, u->usbs);
    avr_cycle_count_t cpb = (avr_cycle_count_t)(ubrr + 1u) * (avr_regbit_get(avr, u->u2x) ? 8u : 16u) * bits;
    u->cycles_per_byte = cpb;
}

/* The ATmega328P's 26 interrupt vectors, 4 bytes each, from address 0. */
#define VECTORS_END (26u * 4u)

static int is_reti(const avr_t *avr, avr_flashaddr_t pc)
{
    if (pc + 1 > avr->flashend) return 0;
    return ((unsigned)avr->flash[pc] | ((unsigned)avr->flash[pc + 1] << 8)) == 0x9518u;
}

/* The I/O address (0..63) that the instruction at pc writes with OUT, or -1.
 * OUT A, Rr is 1011 1AAr rrrr AAAA. */
static int out_port(const avr_t *avr, avr_flashaddr_t pc)
{
    unsigned op;
    if (pc + 1 > avr->flashend) return -1;
    op = (unsigned)avr->flash[pc] | ((unsigned)avr->flash[pc + 1] << 8);
    if ((op & 0xF800u) != 0xB800u) return -1;
    return (int)(((op >> 5) & 0x30u) | (op & 0x0Fu));
}

static int open_pty(int *keep_slave)
{
    struct termios t;
    char *name;
    int m = posix_openpt(O_RDWR | O_NOCTTY);
    if (m < 0 || grantpt(m) < 0 || unlockpt(m) < 0 || !(name = ptsname(m))) {
        perror("simavr-uno: pty");
        exit(1);
    }
    /* raw, so the line discipline never echoes or rewrites a byte; closed
     * again so that the master sees a hangup until the host opens it */
    *keep_slave = open(name, O_RDWR | O_NOCTTY);
    if (*keep_slave < 0 || tcgetattr(*keep_slave, &t) < 0) {
        perror("simavr-uno: pty slave");
        exit(1);
    }
    cfmakeraw(&t);
    tcsetattr(*keep_slave, TCSANOW, &t);
    close(*keep_slave);
    fcntl(m, F_SETFL, fcntl(m, F_GETFL) | O_NONBLOCK);
    printf("fixray-simavr: pty %s\n", name);
    fflush(stdout);
    return m;
}

/* A real Uno resets when the host opens its port (the bridge's DTR pulses
 * RESET) and Optiboot waits before the sketch starts, so the boot HELLO comes
 * after the host's open has flushed its input. Here the AVR is held until the
 * host has the pty open, plus a grace for pyserial to finish opening (it
 * flushes the input last): otherwise that flush can cut the boot HELLO and
 * the host counts a CRC error no board would cause. Then the slave is kept
 * open, so reads never see EIO between host sessions. */
static int wait_for_host(int m)
{
    struct pollfd p;
    int fd;
    for (;;) {
        p.fd = m;
        p.events = POLLIN;
        p.revents = 0;
        if (poll(&p, 1, 5) < 0 && errno != EINTR) break;
        if (stop_requested || !(p.revents & POLLHUP)) break;
    }
    if (!stop_requested) poll(NULL, 0, 50);
    fd = open(ptsname(m), O_RDWR | O_NOCTTY);
    if (fd < 0) {
        perror("simavr-uno: pty slave");
        exit(1);
    }
    return fd;
}

static void usage(void)
{
    fprintf(stderr, "usage: simavr-uno [--stats FILE] [--profile FILE] [--wire] [--timing FILE] "
                    "[--mcu NAME] [--freq HZ] FIRMWARE.elf\n");
    exit(2);
}

int main(int argc, char **argv)
{
    const char *stats = NULL, *profile = NULL, *timing = NULL, *mcu = "atmega328p", *elf = NULL;
    int wire = 0;
    avr_io_t *io;
    static uint64_t pc_cycles[1u << 15];   /* per flash word: 32 KB of flash */
    unsigned long freq = 16000000ul;
    elf_firmware_t fw;
    avr_t *avr;
    bridge b;
    uint32_t flags = 0;
    uint16_t min_sp, sp;
    /* the stack's bytes when it was deepest, and the pc then: the return
     * addresses in it name the call chain (tools/uno_profile.py --stack) */
    static uint8_t deepest[4096];
    unsigned deepest_len = 0;
    avr_flashaddr_t deepest_pc = 0;
    int slave = -1, state = cpu_Running, i, sp_half_written = 0;
    /* the stack outside interrupts and the deepest any interrupt went below
     * its entry: a worst case is the first plus the second, whether or not
     * an interrupt happened to arrive at the main line's deepest point */
    uint16_t main_min_sp, isr_entry_sp = 0, isr_min_sp = 0, isr_depth = 0;
    int in_isr = 0;
    struct sigaction sa;

    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--stats") == 0 && i + 1 < argc) stats = argv[++i];
        else if (strcmp(argv[i], "--profile") == 0 && i + 1 < argc) profile = argv[++i];
        else if (strcmp(argv[i], "--wire") == 0) wire = 1;
        else if (strcmp(argv[i], "--timing") == 0 && i + 1 < argc) timing = argv[++i];
        else if (strcmp(argv[i], "--mcu") == 0 && i + 1 < argc) mcu = argv[++i];
        else if (strcmp(argv[i], "--freq") == 0 && i + 1 < argc) freq = strtoul(argv[++i], NULL, 10);
        else if (argv[i][0] != '-' && !elf) elf = argv[i];
        else usage();
    }
    if (!elf) usage();

    memset(&fw, 0, sizeof fw);
    if (elf_read_firmware(elf, &fw) != 0) {
        fprintf(stderr, "simavr-uno: cannot read %s\n", elf);
        return 1;
    }
    /* the image carries no simavr metadata (it is the flashable ELF), so the
     * part and its clock come from here: an Uno's 16 MHz crystal */
    strncpy(fw.mmcu, mcu, sizeof fw.mmcu - 1);
    fw.frequency = (uint32_t)freq;
    avr = avr_make_mcu_by_name(fw.mmcu);
    if (!avr) {
        fprintf(stderr, "simavr-uno: simavr has no part %s\n", fw.mmcu);
        return 1;
    }
    avr_init(avr);
    avr->log = LOG_WARNING;   /* stdout carries only the pty line */
    avr_load_firmware(avr, &fw);

    /* no console echo of the firmware's output, and no usleep when the
     * firmware polls the status register: we want every cycle simulated */
    avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
    flags &= ~(uint32_t)(AVR_UART_FLAG_STDIO | AVR_UART_FLAG_POLL_SLEEP);
    avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);

    memset(&b, 0, sizeof b);
    b.xon = 1;   /* the FIFO starts empty; XOFF arrives when it fills */
    b.wire = wire;
    b.avr = avr;
    if (timing && !(b.timing = fopen(timing, "w"))) {
        perror(timing);
        return 1;
    }
    for (io = avr->io_port; io; io = io->next)   /* USART0's state, for --wire */
        if (io->kind && strcmp(io->kind, "uart") == 0 && ((avr_uart_t *)io)->name == '0')
            b.uart = (avr_uart_t *)io;
    if (wire && !b.uart) {
        fprintf(stderr, "simavr-uno: no USART0 in this part\n");
        return 1;
    }
    b.uart_in = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT),
                            uart_output, &b);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON),
                            uart_xon, &b);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF),
                            uart_xoff, &b);

    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;   /* no SA_RESTART: a blocked poll returns */
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGINT, &sa, NULL);
    signal(SIGPIPE, SIG_IGN);

    b.fd = open_pty(&slave);
    slave = wait_for_host(b.fd);
    the_bridge = &b;
    clock_hz = (uint32_t)freq;
    avr->sleep = sleep_until_input;
    min_sp = (uint16_t)(avr->data[R_SPL] | (avr->data[R_SPH] << 8));
    main_min_sp = min_sp;
    while (!stop_requested && state != cpu_Done && state != cpu_Crashed) {
        for (i = 0; i < RUN_SLICE; i++) {
            avr_flashaddr_t pc = avr->pc;
            avr_cycle_count_t c0 = avr->cycle;
            int io = out_port(avr, pc);
            int reti = is_reti(avr, pc);
            state = avr_run(avr);
            if (profile) pc_cycles[(pc >> 1) & ((1u << 15) - 1)] += avr->cycle - c0;
            /* A frame is made by writing SPH, then SREG, then SPL (interrupts
             * off): in between, SP is the new high byte with the old low
             * byte, up to 255 bytes off. Samples wait for the SPL write. */
            if (io == R_SPH - 0x20) sp_half_written = 1;
            else if (io == R_SPL - 0x20) sp_half_written = 0;
            if (sp_half_written) {
                if (state != cpu_Running) break;
                continue;
            }
            /* the stack pointer after every instruction: its low-water mark
             * is the deepest the stack went, interrupts included */
            sp = (uint16_t)(avr->data[R_SPL] | (avr->data[R_SPH] << 8));
            if (in_isr && reti) {
                if ((uint16_t)(isr_entry_sp - isr_min_sp) > isr_depth)
                    isr_depth = (uint16_t)(isr_entry_sp - isr_min_sp);
                in_isr = 0;
            }
            if (!in_isr && avr->pc > 0 && avr->pc < VECTORS_END && !(pc > 0 && pc < VECTORS_END)) {
                /* taken after the instruction at pc: its return address is pushed */
                in_isr = 1;
                isr_entry_sp = (uint16_t)(sp + 2);
                isr_min_sp = sp;
                if (isr_entry_sp < main_min_sp) main_min_sp = isr_entry_sp;
            } else if (in_isr) {
                if (sp < isr_min_sp) isr_min_sp = sp;
            } else if (sp < main_min_sp) {
                main_min_sp = sp;
            }
            if (sp < min_sp) {
                min_sp = sp;
                deepest_pc = avr->pc;
                deepest_len = avr->ramend > sp ? (unsigned)(avr->ramend - sp) : 0;
                if (deepest_len > sizeof deepest) deepest_len = sizeof deepest;
                memcpy(deepest, avr->data + sp + 1, deepest_len);
            }
            if (state != cpu_Running) break;   /* asleep or stopped: see to the pty */
        }
        if (b.uart) fix_char_time(avr, b.uart);
        if (b.out_len) flush_out(&b);
        service_input(&b, avr);
    }
    if (b.out_len) flush_out(&b);
    if (b.timing) {
        fprintf(b.timing, "cpb %llu\n", b.uart ? (unsigned long long)b.uart->cycles_per_byte : 0ull);
        fclose(b.timing);
    }
    if (state == cpu_Crashed) fprintf(stderr, "simavr-uno: the AVR crashed at pc 0x%04x\n", avr->pc);
    if (stats) {
        FILE *f = fopen(stats, "w");
        if (f) {
            unsigned k;
            fprintf(f, "{\"mcu\": \"%s\", \"frequency\": %lu, \"cycles\": %llu, "
                       "\"ramend\": %u, \"min_sp\": %u, \"crashed\": %s, "
                       "\"main_min_sp\": %u, \"isr_depth\": %u, \"overruns\": %lu, "
                       "\"min_sp_pc\": %u, \"min_sp_stack\": \"",
                    fw.mmcu, freq, (unsigned long long)avr->cycle, (unsigned)avr->ramend,
                    (unsigned)min_sp, state == cpu_Crashed ? "true" : "false",
                    (unsigned)main_min_sp, (unsigned)isr_depth, b.overruns,
                    (unsigned)deepest_pc);
            for (k = 0; k < deepest_len; k++) fprintf(f, "%02x", deepest[k]);
            fprintf(f, "\"}\n");
            fclose(f);
        }
    }
    if (profile) {
        FILE *f = fopen(profile, "w");
        if (f) {
            unsigned w;
            for (w = 0; w < (1u << 15); w++)
                if (pc_cycles[w]) fprintf(f, "%x %llu\n", w << 1, (unsigned long long)pc_cycles[w]);
            fclose(f);
        }
    }
    if (slave >= 0) close(slave);
    close(b.fd);
    return state == cpu_Crashed ? 1 : 0;
}
