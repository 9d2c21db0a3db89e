#!/usr/bin/env python3
"""Writes the battery's crafted image files into the folder given (headers only for bombs)."""
import struct
import sys
import zlib
import os

out = sys.argv[1]


def png_chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def png_header(path, w, h):
    # A valid signature and IHDR of w x h RGB, then a tiny IDAT: the decoder must refuse the size
    # before it allocates.
    ihdr = struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)
    data = b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", ihdr)
    data += png_chunk(b"IDAT", zlib.compress(b"\0" * 64)) + png_chunk(b"IEND", b"")
    open(path, "wb").write(data)


def jpeg_header(path, w, h):
    soi = b"\xff\xd8"
    app0 = b"\xff\xe0" + struct.pack(">H", 16) + b"JFIF\0\x01\x01\0\0\x01\0\x01\0\0"
    q = b"\xff\xdb" + struct.pack(">H", 67) + b"\0" + bytes([1] * 64)
    sof = b"\xff\xc0" + struct.pack(">HBHHB", 11, 8, h, w, 1) + b"\x01\x11\x00"
    # Huffman tables (DC and AC, minimal) and SOS, then garbage and EOI.
    dht = b"\xff\xc4" + struct.pack(">H", 3 + 16 + 1) + b"\x00" + bytes([1] + [0] * 15) + b"\x00"
    dht += b"\xff\xc4" + struct.pack(">H", 3 + 16 + 1) + b"\x10" + bytes([1] + [0] * 15) + b"\x00"
    sos = b"\xff\xda" + struct.pack(">HB", 8, 1) + b"\x01\x00\x00\x3f\x00"
    open(path, "wb").write(soi + app0 + q + sof + dht + sos + b"\x00" * 256 + b"\xff\xd9")


def tiff(path, w, h, bits, sample_format, spp, pixel_bytes, compression=1):
    """Little-endian baseline TIFF, one strip holding pixel_bytes."""
    entries = []

    def tag(t, typ, count, value):
        entries.append((t, typ, count, value))

    data_offset = 8
    ifd_offset = data_offset + len(pixel_bytes)
    ifd_offset += ifd_offset % 2
    tag(256, 4, 1, w)
    tag(257, 4, 1, h)
    tag(258, 3, 1, bits)
    tag(259, 3, 1, compression)
    tag(262, 3, 1, 1)  # BlackIsZero
    tag(273, 4, 1, data_offset)
    tag(277, 3, 1, spp)
    tag(278, 4, 1, h)
    tag(279, 4, 1, len(pixel_bytes))
    tag(339, 3, 1, sample_format)
    body = b"II*\0" + struct.pack("<I", ifd_offset) + pixel_bytes
    body += b"\0" * (ifd_offset - len(body))
    body += struct.pack("<H", len(entries))
    for t, typ, count, value in entries:
        if typ == 3:
            body += struct.pack("<HHIHH", t, typ, count, value, 0)
        else:
            body += struct.pack("<HHII", t, typ, count, value)
    body += struct.pack("<I", 0)
    open(path, "wb").write(body)


w, h = 64, 48
nan = struct.pack("<f", float("nan"))
half = struct.pack("<f", 0.5)
tiff(os.path.join(out, "nan.tif"), w, h, 32, 3, 1, b"".join(nan if i % 7 == 0 else half for i in range(w * h)))
tiff(os.path.join(out, "inf.tif"), w, h, 32, 3, 1, b"".join(struct.pack("<f", float("inf")) if i % 5 == 0 else half for i in range(w * h)))
# 1-bit 200000 x 200000 (5 GB as 8-bit) from a few bytes of PackBits.
tiff(os.path.join(out, "bomb1bit.tif"), 200000, 200000, 1, 1, 1, b"\x81\x00" * 64, compression=32773)
png_header(os.path.join(out, "huge.png"), 30000, 30000)
jpeg_header(os.path.join(out, "huge.jpg"), 30000, 30000)
png_header(os.path.join(out, "huge_narrow.png"), 1, 2000000000)
# A truncated real-looking PNG: signature and IHDR only.
open(os.path.join(out, "truncated.png"), "wb").write(
    b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", struct.pack(">IIBBBBB", 64, 48, 8, 0, 0, 0, 0)))
