#!/usr/bin/env node
// pico.mjs - fixray's Raspberry Pi Pico image under rp2040js (the Wokwi simulator's RP2040),
// its UART0 on a TCP socket on 127.0.0.1, for `--device rp2040js-pico`.
//
//     node tools/rp2040js/pico.mjs IMAGE.uf2 [--port N]
//
// It loads the UF2 file a user copies to the Pico's boot drive into the simulated flash and
// then does what the boot ROM does (rp2040js ships no ROM, and none is fetched): checks
// boot2's CRC-32, copies boot2 to the top of SRAM and calls it with lr = 0; boot2 sets up the
// flash and enters the image through its vector table. It prints "listening on PORT" on
// stderr, accepts one connection, and only then starts the chip, so the boot HELLO is not
// lost (as QEMU's wait=on). It ends when the connection or its standard input closes.
//
// Receive: the host's bytes enter the UART's 32-byte FIFO only while the FIFO has room, so a
// firmware that masks its receive interrupt holds the sender off and no byte is lost (QEMU's
// UARTs do the same). Time: the simulation clock advances by rp2040js's cycle count of each
// instruction at 125 MHz; while the core sleeps with nothing to receive, the simulation
// waits and no time passes. SysTick, the firmware's tick source, counts those cycles.
import { createServer } from 'node:net';
import { readFileSync } from 'node:fs';
import { RP2040 } from 'rp2040js';

const FLASH_BASE = 0x10000000;
const SRAM_END = 0x20042000;
const BOOT2_COPY = SRAM_END - 256;
const NS_PER_CYCLE = 8;   // 125 MHz, as the firmware programs clk_sys
const UF2_MAGIC = [0x0a324655, 0x9e5d5157, 0x0ab16f30];
const RP2040_FAMILY = 0xe48bff56;

function fail(msg) {
  process.stderr.write(`pico.mjs: ${msg}\n`);
  process.exit(2);
}

function loadUf2(mcu, path) {
  const buf = readFileSync(path);
  if (buf.length === 0 || buf.length % 512 !== 0) fail(`${path}: not a UF2 file (size ${buf.length})`);
  for (let off = 0; off < buf.length; off += 512) {
    const w = (i) => buf.readUInt32LE(off + 4 * i);
    if (w(0) !== UF2_MAGIC[0] || w(1) !== UF2_MAGIC[1] || buf.readUInt32LE(off + 508) !== UF2_MAGIC[2])
      fail(`${path}: block ${off / 512} has no UF2 magic`);
    if (!(w(2) & 0x2000) || w(7) !== RP2040_FAMILY) fail(`${path}: block ${off / 512} is not for the RP2040`);
    const addr = w(3), size = w(4);
    if (size > 476 || addr < FLASH_BASE || addr + size > FLASH_BASE + mcu.flash.length)
      fail(`${path}: block ${off / 512} writes outside the flash`);
    mcu.flash.set(buf.subarray(off + 32, off + 32 + size), addr - FLASH_BASE);
  }
}

function crc32Mpeg2(bytes) {
  let crc = 0xffffffff;
  for (const b of bytes) {
    crc ^= b << 24;
    for (let k = 0; k < 8; k++) crc = crc & 0x80000000 ? ((crc << 1) ^ 0x04c11db7) >>> 0 : (crc << 1) >>> 0;
  }
  return crc >>> 0;
}

// The boot ROM's part: boot2 runs only if its checksum holds.
function bootLikeTheRom(mcu) {
  const boot2 = mcu.flash.subarray(0, 256);
  const want = Buffer.from(boot2).readUInt32LE(252);
  if (crc32Mpeg2(boot2.subarray(0, 252)) !== want)
    fail('boot2 checksum is wrong: the boot ROM would not run this image');
  mcu.sram.set(boot2, BOOT2_COPY - 0x20000000);
  mcu.core.SP = SRAM_END;
  mcu.core.LR = 0;
  mcu.core.PC = BOOT2_COPY;
}

const args = process.argv.slice(2);
const image = args[0];
if (!image || image.startsWith('-')) fail('usage: pico.mjs IMAGE.uf2 [--port N]');
const portArg = args.indexOf('--port');
const port = portArg >= 0 ? Number(args[portArg + 1]) : 0;

const mcu = new RP2040();
mcu.logger = { debug() {}, info() {}, warn() {}, error(tag, msg) { process.stderr.write(`rp2040js: ${tag}: ${msg}\n`); } };
loadUf2(mcu, image);
bootLikeTheRom(mcu);

const uart = mcu.uart[0];
const rx = [];          // the host's bytes not yet in the UART's FIFO
let rxHead = 0;
let tx = [];
let sock = null;
let running = false;

uart.onByte = (b) => { tx.push(b); };

function feed() {
  while (rxHead < rx.length && !uart.rxFIFO.full) uart.feedByte(rx[rxHead++]);
  if (rxHead === rx.length) { rx.length = 0; rxHead = 0; }
}

function flushTx() {
  if (tx.length && sock) { sock.write(Buffer.from(tx)); tx = []; }
}

// Runs in slices so the socket's events are served between them.
function run() {
  running = true;
  const { core, clock } = mcu;
  for (let i = 0; i < 200000; i++) {
    if (rxHead < rx.length && (i & 63) === 0) feed();
    if (core.waiting) {
      feed();   // a byte for the FIFO raises the UART's interrupt, which wakes the core
      if (core.waiting) {
        // asleep with nothing to give it: only a timer could wake it, and no request
        // waits for one, so the simulation waits for the host and no time passes
        flushTx();
        running = false;
        return;
      }
    }
    clock.tick(core.executeInstruction() * NS_PER_CYCLE);
  }
  flushTx();
  setImmediate(run);
}

const server = createServer((s) => {
  if (sock) { s.destroy(); return; }
  sock = s;
  server.close();
  s.setNoDelay(true);
  s.on('data', (d) => {
    for (const b of d) rx.push(b);
    if (!running) setImmediate(run);
  });
  s.on('close', () => process.exit(0));
  s.on('error', () => process.exit(0));
  setImmediate(run);
});
server.listen(port, '127.0.0.1', () => {
  process.stderr.write(`listening on ${server.address().port}\n`);
});
process.stdin.on('end', () => process.exit(0));
process.stdin.on('error', () => process.exit(0));
process.stdin.resume();
