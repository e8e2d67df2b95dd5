#!/usr/bin/python3
"""Writes tests/fuzz/corpus/frame/: the frame fuzzer's seed programs.

Each seed is a program in frame_fuzzer.cpp's input language: byte 0 picks the
scenario (index % 5) and the scalar ((byte // 5) % 3: double, float, Q16);
then operations, each an opcode byte (% 10) and its arguments:
  0 raw frame to firmware   id-byte [u16 if id-byte >= 224] dlc-byte 8 bytes
  1 State to firmware       bit(scale) i32 pos, i32 vel, counter
  2 RunControl to firmware  command, bit, [u32 period], counter, bit, [u16 nonce]
  3 raw frame to plant      as 0
  4 Command to plant        bit(scale) i32 u, counter, echo, flags, digest
  5 FaultInject to plant    mode, u16 delta*1e4, counter
  6 flip a bit of the last honest frame   bit-index, bit(to plant)
  7 lockstep periods        n (1 + n % 8)
  8 the plant's start       bit(real time), u16 nonce
  9 one service of the task how [u16 step when real time and how is even]
Run it again after changing that language (the committed seeds must stay
valid programs of it): /usr/bin/python3 tests/fuzz/make_frame_seeds.py
"""
import os
import struct

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus", "frame")


def start(realtime=False, nonce=0x1234):
    return bytes([8, 1 if realtime else 0]) + struct.pack("<H", nonce)


def periods(n):
    out = b""
    while n > 0:
        k = min(n, 8)
        out += bytes([7, k - 1])
        n -= k
    return out


def raw(op, id_byte, dlc, data, wide_id=None):
    b = bytes([op, id_byte])
    if id_byte >= 224:
        b += struct.pack("<H", wide_id)
    return b + bytes([dlc]) + bytes(data)


def run_control(command, nonce=None, counter=1):
    b = bytes([2, command, 1, counter])
    return b + (bytes([1]) if nonce is None else bytes([0]) + struct.pack("<H", nonce))


def state(pos_raw, vel_raw, counter):
    return bytes([1, 1]) + struct.pack("<ii", pos_raw, vel_raw) + bytes([counter])


def command(u_raw, counter, echo, flags, digest):
    return bytes([4, 1]) + struct.pack("<i", u_raw) + bytes([counter, echo, flags, digest])


SEEDS = {
    # The honest lockstep loop of each scenario and scalar.
    "lockstep_spsd_double": bytes([0]) + start() + periods(64),
    "lockstep_z00_float": bytes([1 + 5]) + start() + periods(64),
    "lockstep_pd_fixed": bytes([2 + 10]) + start() + periods(64),
    "lockstep_loss10_double": bytes([3]) + start() + periods(64),
    "lockstep_compensated_double": bytes([4]) + start() + periods(32),
    # Real time: timer ticks with and without a fresh State, overruns, and
    # event-triggered ServeState.
    "realtime_ticks": bytes([0]) + start(True) + (periods(1) + bytes([9, 1, 9, 3])) * 12
    + bytes([9, 0]) + struct.pack("<H", 500) + periods(4),
    # Floods between honest periods: a random frame on an unrelated id, on the
    # State id, a forged State, a forged Command, a FaultInject.
    "flood_between_periods": bytes([0]) + start() + periods(4)
    + raw(0, 250, 8, range(8), wide_id=0x123) + periods(2)
    + raw(0, 0, 8, [0xA5] * 8) + periods(2)
    + state(2_000_000, -50_000, 7) + periods(2)
    + command(618_500_000, 3, 3, 0, 0x5A) + periods(2)
    + bytes([5, 1, 0x88, 0x13, 1]) + periods(4),
    # A forged RunControl stop (another nonce), then the run's own stop.
    "forged_and_real_stop": bytes([0]) + start(nonce=0x4242) + periods(8)
    + run_control(3, nonce=0x0001, counter=1) + periods(4)
    + run_control(3, nonce=None, counter=1) + periods(2),
    # Every bit of the last honest frame flipped in turn, both directions.
    "bit_flips": bytes([0]) + start() + b"".join(periods(1) + bytes([6, b, b & 1]) for b in range(0, 64, 5)),
}


def main():
    os.makedirs(OUT, exist_ok=True)
    for name, data in SEEDS.items():
        with open(os.path.join(OUT, name), "wb") as f:
            f.write(data)
    print(f"{len(SEEDS)} seeds in {OUT}")


if __name__ == "__main__":
    main()
