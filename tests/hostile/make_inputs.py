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


# --- more forged images (the second battery) --------------------------------------------------
def write(name, data):
    open(os.path.join(out, name), "wb").write(data)


def png_image(w, h, bit_depth=8, colour_type=0, rows=None, interlace=0, extra=b""):
    channels = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}[colour_type]
    row_bytes = (w * channels * bit_depth + 7) // 8
    raw = rows if rows is not None else b"".join(b"\0" + bytes((x * 3 + y) & 0xFF for x in range(row_bytes)) for y in range(h))
    ihdr = struct.pack(">IIBBBBB", w, h, bit_depth, colour_type, 0, 0, interlace)
    return (b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", ihdr) + extra +
            png_chunk(b"IDAT", zlib.compress(raw, 9)) + png_chunk(b"IEND", b""))


good = png_image(64, 48)
bad_crc = bytearray(good)
bad_crc[29] ^= 0xFF  # IHDR's CRC
write("png_badcrc.png", bytes(bad_crc))
write("png_zero.png", png_image(0, 0, rows=b""))
write("png_noplte.png", png_image(64, 48, 8, 3))
write("png_rgba16.png", png_image(16, 12, 16, 6))
write("png_adam7.png", png_image(33, 17, 8, 2, interlace=1))
write("png_idat_cut.png", good[: len(good) - 40])
write("png_bitdepth3.png", png_image(8, 8, 3, 0, rows=b"\0" * 8 * 4))
# Decompression bombs: a few kB of deflate that inflate to 400 MP (refused from the header) and
# to 16 MP of zeros under a 64 MP header: most of the rows missing.
write("png_bomb400mp.png", png_image(20000, 20000, rows=b"\0" * (20001 * 64)))
bomb = zlib.compress(b"\0" * (4001 * 4000), 9)
write("png_bomb16mp.png", b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", struct.pack(">IIBBBBB", 4000, 4000, 8, 0, 0, 0, 0))
      + png_chunk(b"IDAT", bomb) + png_chunk(b"IEND", b""))
bomb = zlib.compress(b"\0" * (2001 * 2000), 9)
write("png_bomb4mp.png", b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", struct.pack(">IIBBBBB", 2000, 2000, 8, 0, 0, 0, 0))
      + png_chunk(b"IDAT", bomb) + png_chunk(b"IEND", b""))
write("png_chunk_huge.png", good[:33] + struct.pack(">I", 0x7FFFFFF0) + b"tEXt" + b"x" * 64)
write("empty.png", b"")
write("text.png", b"hello, not an image\n")
write("random.jpg", bytes((i * 7919 + 13) & 0xFF for i in range(10000)))


def jpeg_sof(w, h, components=1, sos=True, body=b"\x00" * 256):
    soi = b"\xff\xd8"
    q = b"\xff\xdb" + struct.pack(">H", 67) + b"\0" + bytes([1] * 64)
    comps = b"".join(bytes([i + 1, 0x11, 0]) for i in range(components))
    sof = b"\xff\xc0" + struct.pack(">HBHHB", 8 + 3 * components, 8, h, w, components) + comps
    dht = b"\xff\xc4" + struct.pack(">H", 3 + 16 + 1) + b"\x00" + bytes([1] + [0] * 15) + b"\x00"
    dht += b"\xff\xc4" + struct.pack(">H", 3 + 16 + 1) + b"\x10" + bytes([1] + [0] * 15) + b"\x00"
    scan = b"\xff\xda" + struct.pack(">HB", 6 + 2 * components, components)
    scan += b"".join(bytes([i + 1, 0]) for i in range(components)) + b"\x00\x3f\x00"
    return soi + q + sof + dht + (scan + body if sos else b"") + b"\xff\xd9"


write("jpeg_nosos.jpg", jpeg_sof(64, 48, sos=False))
write("jpeg_cmyk.jpg", jpeg_sof(64, 48, components=4))
write("jpeg_zero.jpg", jpeg_sof(0, 0))
write("jpeg_65500.jpg", jpeg_sof(65500, 65500))
write("jpeg_cut.jpg", jpeg_sof(64, 48)[:200])


def tiff_custom(entries, pixel_bytes=b"", next_ifd=0, ifd_at=None):
    ifd_offset = ifd_at if ifd_at is not None else 8 + len(pixel_bytes) + (len(pixel_bytes) % 2)
    body = b"II*\0" + struct.pack("<I", ifd_offset) + pixel_bytes
    body += b"\0" * (ifd_offset - len(body))
    body += struct.pack("<H", len(entries))
    for t, typ, count, value in sorted(entries):
        if typ == 3:
            body += struct.pack("<HHIHH", t, typ, count, value, 0)
        else:
            body += struct.pack("<HHII", t, typ, count, value)
    nxt = next_ifd if next_ifd != -1 else ifd_offset
    return body + struct.pack("<I", nxt)


def strip_tags(w, h, bits, spp, offset, count, compression=1):
    return [(256, 4, 1, w), (257, 4, 1, h), (258, 3, 1, bits), (259, 3, 1, compression),
            (262, 3, 1, 1 if spp < 3 else 2), (273, 4, 1, offset), (277, 3, 1, spp),
            (278, 4, 1, h), (279, 4, 1, count)]


px = bytes(range(256)) * 12
write("tiff_loop.tif", tiff_custom(strip_tags(64, 48, 8, 1, 8, 3072), px, next_ifd=-1))
write("tiff_strip_beyond.tif", tiff_custom(strip_tags(64, 48, 8, 1, 1 << 30, 3072), px))
write("tiff_count_huge.tif", tiff_custom(strip_tags(64, 48, 8, 1, 8, 0xFFFFFFF0), px))
write("tiff_zero.tif", tiff_custom(strip_tags(0, 48, 8, 1, 8, 3072), px))
write("tiff_bps64.tif", tiff_custom(strip_tags(8, 8, 64, 1, 8, 512) + [(339, 3, 1, 3)], px[:512]))
write("tiff_spp1000.tif", tiff_custom(strip_tags(2, 2, 8, 1000, 8, 4000), px))
write("tiff_lzw_junk.tif", tiff_custom(strip_tags(64, 48, 8, 1, 8, 3072, compression=5), px))
write("tiff_tiled_bomb.tif", tiff_custom([(256, 4, 1, 100000), (257, 4, 1, 100000), (258, 3, 1, 8),
                                          (259, 3, 1, 1), (262, 3, 1, 1), (277, 3, 1, 1),
                                          (322, 3, 1, 16), (323, 3, 1, 16), (324, 4, 1, 8),
                                          (325, 4, 1, 256)], px[:256]))
write("tiff_jpeg_junk.tif", tiff_custom(strip_tags(64, 48, 8, 1, 8, 3072, compression=7), px))
write("tiff_noifd.tif", b"II*\0" + struct.pack("<I", 1 << 20))
write("pnm_huge.pgm", b"P5\n100000 100000\n255\n" + b"\0" * 64)
write("pnm_maxval0.pgm", b"P5\n4 4\n0\n" + b"\0" * 16)
write("pnm_negative.pgm", b"P2\n-4 4\n255\n1 2 3 4\n")
write("pnm_cut.ppm", b"P6\n64 48\n255\n" + b"\x80" * 100)
write("pnm_16.pgm", b"P5\n64 48\n65535\n" + b"\x12\x34" * (64 * 48))
write("pnm_maxval_huge.pgm", b"P2\n2 2\n99999999999\n1 2 3 4\n")
write("pnm_p4_huge.pbm", b"P4\n2000000000 2\n" + b"\0" * 64)


# --- GPMF payloads and MP4s ---------------------------------------------------------------
def klv(key, type_char, struct_size, repeat, payload):
    return key + type_char + bytes([struct_size]) + struct.pack(">H", repeat) + payload + b"\0" * ((-len(payload)) % 4)


def gpmf(samples=200, scal=100, value=300, gyro_type=b"s", repeat=None, stmp=None):
    gyro = b"".join(struct.pack(">hhh", value, -value // 2, value // 3) for _ in range(samples))
    inner = (klv(b"STNM", b"c", 17, 1, b"Gyroscope (z,x,y)") +
             klv(b"SCAL", b"s", 2, 1, struct.pack(">h", scal)))
    if stmp is not None:
        inner += klv(b"STMP", b"J", 8, 1, struct.pack(">Q", stmp))
    inner += klv(b"GYRO", gyro_type, 6, samples if repeat is None else repeat, gyro)
    strm = klv(b"STRM", b"\0", 1, len(inner), inner)
    return klv(b"DEVC", b"\0", 1, len(strm), strm)


write("gpmf_ok.raw", gpmf())
write("gpmf_scal1.raw", gpmf(scal=1, value=3000))
write("gpmf_scal0.raw", gpmf(scal=0))
write("gpmf_scalneg.raw", gpmf(scal=-100))
write("gpmf_repeat_huge.raw", gpmf(samples=4, repeat=65535))
write("gpmf_stmp_huge.raw", gpmf(stmp=0xFFFFFFFFFFFFFFF0))
write("gpmf_cut.raw", gpmf()[:300])
nest = b""
for _ in range(2000):  # 2000 nested DEVCs
    nest = klv(b"DEVC", b"\0", 1, len(nest) // 1 if len(nest) < 65536 else 65535, nest)
write("gpmf_deep.raw", nest[:65000])


def box(kind, payload, size=None):
    return struct.pack(">I", 8 + len(payload) if size is None else size) + kind + payload


def mp4(payload, stsz_count=None, timescale=1000, chunk_offset=None, moov_size=None, stts_count=None):
    ftyp = box(b"ftyp", b"mp41\0\0\0\0mp41")
    mdat = box(b"mdat", payload)
    off = len(ftyp) + 8 if chunk_offset is None else chunk_offset
    mdhd = box(b"mdhd", struct.pack(">IIIIIHH", 0, 0, 0, timescale, 1001, 0, 0))
    hdlr = box(b"hdlr", struct.pack(">II", 0, 0) + b"meta" + b"\0" * 12 + b"\0")
    stsd = box(b"stsd", struct.pack(">II", 0, 1) + box(b"gpmd", b"\0" * 6 + struct.pack(">H", 1)))
    stts = box(b"stts", struct.pack(">IIII", 0, 1, 1 if stts_count is None else stts_count, 1001))
    stsc = box(b"stsc", struct.pack(">IIIII", 0, 1, 1, 1, 1))
    stsz = box(b"stsz", struct.pack(">III", 0, 0, 1 if stsz_count is None else stsz_count) + struct.pack(">I", len(payload)))
    stco = box(b"stco", struct.pack(">II", 0, 1) + struct.pack(">I", off))
    stbl = box(b"stbl", stsd + stts + stsc + stsz + stco)
    mdia = box(b"mdia", mdhd + hdlr + box(b"minf", stbl))
    moov = box(b"moov", box(b"trak", mdia), size=moov_size)
    return ftyp + mdat + moov


ok = gpmf()
write("mp4_ok.mp4", mp4(ok))
write("mp4_stsz_huge.mp4", mp4(ok, stsz_count=0xFFFFFFFF))
write("mp4_timescale0.mp4", mp4(ok, timescale=0))
write("mp4_offset_beyond.mp4", mp4(ok, chunk_offset=0xFFFFFF00))
write("mp4_moov_huge.mp4", mp4(ok, moov_size=0xFFFFFFF0))
write("mp4_stts_huge.mp4", mp4(ok, stts_count=0xFFFFFFFF))
write("mp4_scal1.mp4", mp4(gpmf(scal=1, value=3000)))
write("mp4_box0.mp4", box(b"ftyp", b"mp41\0\0\0\0mp41") + struct.pack(">I", 0) + b"moov" + b"\0" * 64)
write("mp4_largesize.mp4", box(b"ftyp", b"mp41\0\0\0\0mp41") + struct.pack(">I", 1) + b"moov" + struct.pack(">Q", 0xFFFFFFFFFFFFFFF0) + b"\0" * 64)
