#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Copies a recording (../shared/RECORDING.md) with another white balance.

    scripts/white-balance.py SRC DST R,G,B

Every colour frame's red, green and blue values are multiplied by R, G and B (rounded,
clipped to 0..255); depth frames, camera.json and truth.jsonl are copied unchanged. It is
how README's white-balance table was made (e.g. 1.08,1,0.92: a warmer camera). Standard
library only; colour frames must be binary PPM (P6, maxval 255), as the format says.
"""
import os
import shutil
import sys


def read_ppm(path):
    with open(path, 'rb') as f:
        data = f.read()
    fields, pos = [], 0
    while len(fields) < 4:  # magic, width, height, maxval; '#' comments between them
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b'#':
            pos = data.index(b'\n', pos) + 1
            continue
        end = pos
        while not data[end:end + 1].isspace():
            end += 1
        fields.append(data[pos:end])
        pos = end
    pos += 1  # the single whitespace byte before the pixels
    if fields[0] != b'P6' or int(fields[3]) != 255:
        raise ValueError(f'{path}: not an 8-bit binary PPM (P6, maxval 255)')
    width, height = int(fields[1]), int(fields[2])
    pixels = data[pos:pos + 3 * width * height]
    if len(pixels) != 3 * width * height:
        raise ValueError(f'{path}: truncated ({len(pixels)} of {3 * width * height} pixel bytes)')
    return width, height, pixels


def main(argv):
    if len(argv) != 4:
        sys.exit('usage: scripts/white-balance.py SRC DST R,G,B')
    src, dst = argv[1], argv[2]
    try:
        gains = [float(x) for x in argv[3].split(',')]
    except ValueError:
        gains = []
    if len(gains) != 3 or not all(0 <= g <= 16 for g in gains):
        sys.exit(f'white-balance: R,G,B must be three numbers in 0..16, got {argv[3]!r}')
    if not os.path.isdir(src):
        sys.exit(f'white-balance: {src} is not a directory')
    names = sorted(os.listdir(src))
    colour = [n for n in names if n.endswith('.color.ppm')]
    if not colour:
        sys.exit(f'white-balance: no NNNNNN.color.ppm in {src}')
    os.makedirs(dst, exist_ok=True)
    # One table per channel: value -> scaled value.
    tables = [bytes(min(255, int(v * g + 0.5)) for v in range(256)) for g in gains]
    for name in names:
        path = os.path.join(src, name)
        if name in colour:
            try:
                width, height, pixels = read_ppm(path)
            except (ValueError, IndexError) as e:
                sys.exit(f'white-balance: {e}' if isinstance(e, ValueError) else f'white-balance: {path}: bad PPM header')
            out = bytearray(pixels)
            for c in range(3):
                out[c::3] = pixels[c::3].translate(tables[c])
            with open(os.path.join(dst, name), 'wb') as f:
                f.write(b'P6\n%d %d\n255\n' % (width, height))
                f.write(out)
        elif name.endswith('.depth.pgm') or name in ('camera.json', 'truth.jsonl'):
            shutil.copyfile(path, os.path.join(dst, name))
    print(f'white-balance: {len(colour)} colour frames of {src} x ({argv[3]}) -> {dst}')


if __name__ == '__main__':
    main(sys.argv)
