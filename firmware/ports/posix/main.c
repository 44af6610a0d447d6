/* The simulated device: the firmware's protocol loop and core, built for the
 * host, behind a pseudo-terminal (default) or a TCP socket. It prints one
 * line, "fixray-sim: pty /dev/pts/N" or "fixray-sim: tcp 127.0.0.1:PORT",
 * then serves until the host closes the link or sends SIGTERM.
 *
 *   --baud N  paces the bytes to the device to a real 8N1 UART at N baud
 *             (N/10 bytes/s), so link-bound behaviour can be measured here.
 *   SIGUSR1   resets the device: its RAM (scene, renderer, protocol state)
 *             and every byte not yet on the wire are lost, and it boots again
 *             (HELLO), as a board does on its reset pin. Fault injection uses
 *             this; see host/fixray/inject.py.
 *
 * A writer thread drains a small transmit queue (the UART's FIFO and DMA on
 * a board) while the protocol loop renders the next line: the pipelining a
 * port with DMA gets. The core and the protocol loop stay single-threaded.
 *
 * It ends with the process that started it, however that one ends: the
 * simulator holds its own pty slave open, so it would never see a hangup, and
 * a host killed with SIGKILL cannot stop it. On Linux the kernel sends it
 * SIGTERM when its parent dies (PR_SET_PDEATHSIG); elsewhere, and as a second
 * line, a blocked read wakes twice a second to see whether it was orphaned.
 *
 * Ticks are this thread's CPU time in nanoseconds: real, but only as steady
 * as the machine it runs on. */
#define _XOPEN_SOURCE 700
#define _DEFAULT_SOURCE
#include <errno.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <arpa/inet.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif

#include "../../proto/fr_device.h"

typedef struct {
    int fd;
    uint8_t buf[4096];
    size_t len, pos;
} posix_link;

static volatile sig_atomic_t reset_requested;
static pid_t parent_pid;   /* who started us: when getppid() differs, it is gone */

/* dies with the parent (see the top of the file); a parent already gone counts */
static void follow_parent(void)
{
    parent_pid = getppid();
#ifdef __linux__
    if (prctl(PR_SET_PDEATHSIG, SIGTERM) != 0) perror("fixray-sim: prctl");
#endif
    if (getppid() != parent_pid) exit(1);
}

static void on_reset_signal(int sig)
{
    (void)sig;
    reset_requested = 1;
}

/* --- transmit queue, drained by the writer thread ---------------------- */

typedef struct {
    pthread_mutex_t mu;
    pthread_cond_t cv;
    uint8_t q[2048];
    size_t head, len;
    long baud;   /* 0: as fast as the link takes them */
    int fd;
} tx_queue;

static tx_queue txq = {PTHREAD_MUTEX_INITIALIZER, PTHREAD_COND_INITIALIZER, {0}, 0, 0, 0, -1};

static uint64_t mono_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

static void sleep_until(uint64_t t)
{
    struct timespec ts;
    ts.tv_sec = (time_t)(t / 1000000000u);
    ts.tv_nsec = (long)(t % 1000000000u);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR) {
    }
}

static void *writer(void *arg)
{
    tx_queue *t = arg;
    uint8_t chunk[256];
    uint64_t next = mono_ns();
    /* at a paced rate, chunks of about 2 ms keep the timing fine-grained */
    size_t most = t->baud ? (size_t)(t->baud / 10 / 500) + 1 : sizeof chunk;
    if (most > sizeof chunk) most = sizeof chunk;
    for (;;) {
        size_t n, i;
        const uint8_t *p = chunk;
        pthread_mutex_lock(&t->mu);
        while (t->len == 0) pthread_cond_wait(&t->cv, &t->mu);
        n = t->len < most ? t->len : most;
        for (i = 0; i < n; i++) chunk[i] = t->q[(t->head + i) % sizeof t->q];
        t->head = (t->head + n) % sizeof t->q;
        t->len -= n;
        pthread_cond_broadcast(&t->cv);
        pthread_mutex_unlock(&t->mu);
        if (t->baud) {   /* 10 bit times per byte; idle time earns no burst */
            uint64_t now = mono_ns();
            if (next < now) next = now;
            next += (uint64_t)n * 10u * 1000000000u / (uint64_t)t->baud;
        }
        while (n > 0) {
            ssize_t w = write(t->fd, p, n);
            if (w < 0 && (errno == EINTR || errno == EAGAIN)) continue;
            if (w < 0) return NULL;   /* link gone: getc will notice too */
            p += w;
            n -= (size_t)w;
        }
        if (t->baud) sleep_until(next);
    }
}

/* a reset loses whatever the UART had not sent yet, mid-frame or not */
static void tx_discard(void)
{
    pthread_mutex_lock(&txq.mu);
    txq.len = 0;
    pthread_cond_broadcast(&txq.cv);
    pthread_mutex_unlock(&txq.mu);
}

/* non-blocking read for fr_device_config.poll: CREDIT frames between lines */
static int link_poll(void *ctx)
{
    posix_link *l = ctx;
    struct pollfd pfd;
    ssize_t n;
    if (reset_requested) return -1;
    if (l->pos < l->len) return l->buf[l->pos++];
    pfd.fd = l->fd;
    pfd.events = POLLIN;
    if (poll(&pfd, 1, 0) != 1 || !(pfd.revents & POLLIN)) return -1;
    n = read(l->fd, l->buf, sizeof l->buf);
    if (n <= 0) return -1;
    l->len = (size_t)n;
    l->pos = 0;
    return l->buf[l->pos++];
}

static int link_getc(void *ctx)
{
    posix_link *l = ctx;
    while (l->pos == l->len) {
        struct pollfd pfd;
        ssize_t n;
        int r;
        pfd.fd = l->fd;
        pfd.events = POLLIN;
        r = poll(&pfd, 1, 500);
        if (r == 0) {   /* idle: still anyone's device? */
            if (getppid() != parent_pid) return FR_ERR_IO;
            continue;
        }
        if (r < 0) {
            if (errno == EINTR && !reset_requested) continue;
            if (errno == EINTR) return FR_ERR_IO;
        }
        n = read(l->fd, l->buf, sizeof l->buf);
        if (n > 0) {
            l->len = (size_t)n;
            l->pos = 0;
        } else if (n < 0 && (errno == EINTR || errno == EAGAIN)) {
            if (reset_requested) return FR_ERR_IO;
            continue;
        } else if (n < 0 && errno == EIO) {
            /* pty: no process has the other side open right now */
            struct timespec ts = {0, 20 * 1000 * 1000};
            nanosleep(&ts, NULL);
        } else {
            return FR_ERR_IO;
        }
    }
    return l->buf[l->pos++];
}

static int link_write(void *ctx, const uint8_t *p, size_t n)
{
    (void)ctx;
    pthread_mutex_lock(&txq.mu);
    while (n > 0) {
        struct timespec ts;
        if (reset_requested) {
            pthread_mutex_unlock(&txq.mu);
            return FR_ERR_IO;
        }
        if (txq.len == sizeof txq.q) {   /* full: wait, but notice a reset */
            clock_gettime(CLOCK_REALTIME, &ts);
            ts.tv_nsec += 10 * 1000 * 1000;
            if (ts.tv_nsec >= 1000000000L) {
                ts.tv_sec++;
                ts.tv_nsec -= 1000000000L;
            }
            pthread_cond_timedwait(&txq.cv, &txq.mu, &ts);
            continue;
        }
        txq.q[(txq.head + txq.len) % sizeof txq.q] = *p++;
        txq.len++;
        n--;
        pthread_cond_broadcast(&txq.cv);
    }
    pthread_mutex_unlock(&txq.mu);
    return 0;
}

static uint64_t cpu_ns(void *ctx)
{
    struct timespec ts;
    (void)ctx;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

static int open_pty(int *keep_slave)
{
    struct termios t;
    char *name;
    int m = posix_openpt(O_RDWR | O_NOCTTY);
    if (m < 0 || grantpt(m) < 0 || unlockpt(m) < 0 || !(name = ptsname(m))) {
        perror("fixray-sim: pty");
        exit(1);
    }
    /* hold the slave open so reads never see EIO between host sessions, and
     * make it raw so the line discipline never echoes or rewrites bytes */
    *keep_slave = open(name, O_RDWR | O_NOCTTY);
    if (*keep_slave < 0 || tcgetattr(*keep_slave, &t) < 0) {
        perror("fixray-sim: pty slave");
        exit(1);
    }
    cfmakeraw(&t);
    tcsetattr(*keep_slave, TCSANOW, &t);
    printf("fixray-sim: pty %s\n", name);
    fflush(stdout);
    return m;
}

static int open_tcp(int port)
{
    struct sockaddr_in a;
    socklen_t alen = sizeof a;
    int one = 1, c;
    int s = socket(AF_INET, SOCK_STREAM, 0);
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_port = htons((uint16_t)port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    setsockopt(s, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (s < 0 || bind(s, (struct sockaddr *)&a, sizeof a) < 0 || listen(s, 1) < 0 ||
        getsockname(s, (struct sockaddr *)&a, &alen) < 0) {
        perror("fixray-sim: tcp");
        exit(1);
    }
    printf("fixray-sim: tcp 127.0.0.1:%d\n", ntohs(a.sin_port));
    fflush(stdout);
    c = accept(s, NULL, NULL);
    if (c < 0) {
        perror("fixray-sim: accept");
        exit(1);
    }
    setsockopt(c, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    close(s);
    return c;
}

static uint8_t rx_buf[FR_RX_MAX];
static uint8_t line[FR_DEVICE_LINE_BYTES];
static fr_scene scene;
static fr_renderer renderer;
static fr_device dev;
static posix_link lnk;

static void usage(void)
{
    fprintf(stderr, "usage: fixray-sim [--pty | --tcp PORT] [--baud N]   (PORT 0: any free port)\n");
    exit(2);
}

int main(int argc, char **argv)
{
    int slave = -1, tcp = -1, i;
    long baud = 0;
    fr_port port;
    fr_device_config cfg = FR_DEVICE_CONFIG(&port, rx_buf, line, &scene, &renderer, link_poll);
    pthread_t tid;
    sigset_t usr1;
    struct sigaction sa;
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--tcp") == 0 && i + 1 < argc) tcp = atoi(argv[++i]);
        else if (strcmp(argv[i], "--baud") == 0 && i + 1 < argc) baud = atol(argv[++i]);
        else if (strcmp(argv[i], "--pty") != 0) usage();
    }
    if (baud < 0) usage();
    follow_parent();
    lnk.fd = tcp >= 0 ? open_tcp(tcp) : open_pty(&slave);
    /* no SA_RESTART: a reset must interrupt a blocking read */
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_reset_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGUSR1, &sa, NULL);
    /* the writer thread never takes the reset signal: block it there */
    sigemptyset(&usr1);
    sigaddset(&usr1, SIGUSR1);
    pthread_sigmask(SIG_BLOCK, &usr1, NULL);
    txq.fd = lnk.fd;
    txq.baud = baud;
    if (pthread_create(&tid, NULL, writer, &txq) != 0) {
        perror("fixray-sim: writer thread");
        return 1;
    }
    pthread_sigmask(SIG_UNBLOCK, &usr1, NULL);
    port.getc = link_getc;
    port.write = link_write;
    port.ticks = cpu_ns;
    port.board = "posix";
    port.tick_unit = "ns-cpu";
    port.ctx = &lnk;
    for (;;) {
        if (fr_device_init(&dev, &cfg) != FR_OK) {
            fprintf(stderr, "fixray-sim: a device buffer is missing or too small\n");
            return 1;
        }
        /* it returns when the link is gone, or a reset asks for a boot */
        if (fr_device_run(&dev) < 0 && !reset_requested) break;
        /* reset: RAM and unsent bytes are lost; boot again */
        reset_requested = 0;
        tx_discard();
        lnk.len = lnk.pos = 0;
        memset(&scene, 0, sizeof scene);
        memset(&renderer, 0, sizeof renderer);
        memset(rx_buf, 0, sizeof rx_buf);
    }
    if (slave >= 0) close(slave);
    return 0;
}
