#!/usr/bin/env python3
"""Writes the fuzz targets' seed corpora: OUT/<target>/<seed> for every target.

Seeds are generated here (small images of every codec variant the readers handle, logs of each
format, camera and lens files, kernel fields) and, where the data folder is there, taken from
../shared/data by path: its files are not copied into the repository (SOURCES.md, "Licences"),
only into the build folder's corpora, and text logs are cut to their first lines so that each
execution stays fast.

usage: fuzz/seeds.py --data ../shared/data --out build-fuzz/fuzz/seeds
"""
import argparse
import json
import os
import struct
import zlib

# ---------------------------------------------------------------------------------- images


def png_chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def png(width, height, bit_depth, colour_type, interlace=0, palette=False):
    """A PNG of a gradient; rows filtered with filter type 1 (Sub) and 0 alternately."""
    channels = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}[colour_type]
    row_bytes = (width * channels * bit_depth + 7) // 8
    raw = b""
    for y in range(height):
        raw += bytes([y % 2]) + bytes((x * 7 + y * 3) & 0xFF for x in range(row_bytes))
    data = b"\x89PNG\r\n\x1a\n"
    data += png_chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, bit_depth, colour_type, 0, 0,
                                           interlace))
    if palette:
        data += png_chunk(b"PLTE", bytes(range(48)))
        data += png_chunk(b"tRNS", bytes([0, 128]))
    data += png_chunk(b"gAMA", struct.pack(">I", 45455))
    data += png_chunk(b"IDAT", zlib.compress(raw))
    return data + png_chunk(b"IEND", b"")


def tiff(width, height, bits, sample_format, spp, tiled=False, big_endian=False):
    """A baseline TIFF: one strip (or one 16x16 tile) of uncompressed samples."""
    e = ">" if big_endian else "<"
    bytes_per_sample = bits // 8 if bits >= 8 else 1
    if tiled:
        pixel_bytes = bytes((i * 5) & 0xFF for i in range(16 * 16 * spp * bytes_per_sample))
    elif bits == 1:
        pixel_bytes = bytes(0xAA for _ in range(((width + 7) // 8) * height))
    else:
        pixel_bytes = bytes((i * 5) & 0xFF for i in range(width * height * spp * bytes_per_sample))
    entries = [(256, 4, 1, width), (257, 4, 1, height), (258, 3, 1, bits), (259, 3, 1, 1),
               (262, 3, 1, 2 if spp >= 3 else 1), (277, 3, 1, spp), (339, 3, 1, sample_format)]
    data_offset = 8
    if tiled:
        entries += [(322, 3, 1, 16), (323, 3, 1, 16), (324, 4, 1, data_offset),
                    (325, 4, 1, len(pixel_bytes))]
    else:
        entries += [(273, 4, 1, data_offset), (278, 4, 1, height), (279, 4, 1, len(pixel_bytes))]
    if spp == 4:
        entries.append((338, 3, 1, 2))  # extra sample: unassociated alpha
    entries.sort()
    ifd_offset = data_offset + len(pixel_bytes) + (len(pixel_bytes) % 2)
    magic = b"MM\0*" if big_endian else b"II*\0"
    body = magic + struct.pack(e + "I", ifd_offset) + pixel_bytes
    body += b"\0" * (ifd_offset - len(body))
    body += struct.pack(e + "H", len(entries))
    for tag, typ, count, value in entries:
        if typ == 3:
            body += struct.pack(e + "HHIHH", tag, typ, count, value, 0)
        else:
            body += struct.pack(e + "HHII", tag, typ, count, value)
    return body + struct.pack(e + "I", 0)


def jpeg(width, height):
    """A baseline JPEG header of one gray component with minimal Huffman tables and a zero scan
    (decodes to flat gray): the data folder's photos are the real JPEG seeds."""
    soi = b"\xff\xd8"
    app0 = b"\xff\xe0" + struct.pack(">H", 16) + b"JFIF\0\x01\x01\0\0\x01\0\x01\0\0"
    dqt = b"\xff\xdb" + struct.pack(">H", 67) + b"\0" + bytes([1] * 64)
    sof = b"\xff\xc0" + struct.pack(">HBHHB", 11, 8, height, width, 1) + b"\x01\x11\x00"
    dht = b"\xff\xc4" + struct.pack(">H", 3 + 16 + 1) + b"\x00" + bytes([1] + [0] * 15) + b"\x00"
    dht += b"\xff\xc4" + struct.pack(">H", 3 + 16 + 1) + b"\x10" + bytes([1] + [0] * 15) + b"\x00"
    sos = b"\xff\xda" + struct.pack(">HB", 8, 1) + b"\x01\x00\x00\x3f\x00"
    return soi + app0 + dqt + sof + dht + sos + b"\x00" * 64 + b"\xff\xd9"


def pnm():
    return {
        "p1.pbm": b"P1\n4 2\n0 1 0 1\n1 0 1 0\n",
        "p2.pgm": b"P2\n# comment\n3 2\n255\n0 128 255\n10 20 30\n",
        "p3.ppm": b"P3\n2 1\n65535\n0 1000 65535 5 6 7\n",
        "p4.pbm": b"P4\n9 2\n" + bytes([0xAA, 0x80, 0x55, 0x00]),
        "p5.pgm": b"P5\n4 2\n255\n" + bytes(range(8)),
        "p5_16.pgm": b"P5\n2 2\n65535\n" + bytes(range(8)),
        "p6.ppm": b"P6\n2 2\n255\n" + bytes(range(12)),
    }


def images():
    return {
        "png": {"gray8.png": png(8, 6, 8, 0), "gray16.png": png(5, 3, 16, 0),
                "gray1.png": png(17, 3, 1, 0), "rgb8.png": png(6, 4, 8, 2),
                "rgb16.png": png(3, 3, 16, 2), "rgba.png": png(4, 4, 8, 6),
                "graya.png": png(4, 4, 8, 4), "palette.png": png(9, 3, 4, 3, palette=True),
                "adam7.png": png(9, 9, 8, 2, interlace=1)},
        "tiff": {"gray8.tif": tiff(6, 4, 8, 1, 1), "gray16_be.tif": tiff(5, 3, 16, 1, 1,
                                                                            big_endian=True),
                 "rgb8.tif": tiff(4, 3, 8, 1, 3), "rgba8.tif": tiff(4, 3, 8, 1, 4),
                 "float.tif": tiff(3, 3, 32, 3, 1), "bilevel.tif": tiff(10, 4, 1, 1, 1),
                 "tiled.tif": tiff(20, 20, 8, 1, 1, tiled=True)},
        "pnm": pnm(),
        "jpeg": {"gray16.jpg": jpeg(16, 16)},
    }

# -------------------------------------------------------------------------------- GPMF, MP4


def klv(key, type_char, struct_size, repeat, payload):
    pad = (-len(payload)) % 4
    return key + type_char + bytes([struct_size]) + struct.pack(">H", repeat) + payload + b"\0" * pad


def gpmf_payload(samples=8, scal=(100,), orin=b"ZXY"):
    gyro = b"".join(struct.pack(">hhh", i, -i, 2 * i) for i in range(samples))
    accl = b"".join(struct.pack(">hhh", 0, -980, 10) for _ in range(samples))
    scal_bytes = b"".join(struct.pack(">h", s) for s in scal)

    def stream(key, name, data):
        inner = (klv(b"STMP", b"J", 8, 1, struct.pack(">Q", 1000)) +
                 klv(b"STNM", b"c", len(name), 1, name) + klv(b"ORIN", b"c", 3, 1, orin) +
                 klv(b"SCAL", b"s", 2, len(scal), scal_bytes) + klv(key, b"s", 6, samples, data))
        return klv(b"STRM", b"\0", 1, len(inner), inner)

    body = klv(b"DVID", b"L", 4, 1, struct.pack(">I", 1)) + stream(
        b"GYRO", b"Gyroscope (z,x,y)", gyro) + stream(b"ACCL", b"Accelerometer", accl)
    return klv(b"DEVC", b"\0", 1, len(body), body)  # a nest: struct size 1, repeat = bytes


def box(kind, payload):
    return struct.pack(">I", 8 + len(payload)) + kind + payload


def full_box(kind, version_flags, payload):
    return box(kind, struct.pack(">I", version_flags) + payload)


def mp4(payloads):
    """A minimal MP4 with one 'meta' track of 'gpmd' samples: ftyp, mdat, moov."""
    ftyp = box(b"ftyp", b"mp41" + struct.pack(">I", 0) + b"mp41")
    mdat_start = len(ftyp) + 8
    mdat = box(b"mdat", b"".join(payloads))
    offsets, offset = [], mdat_start
    for p in payloads:
        offsets.append(offset)
        offset += len(p)
    timescale = 1000
    mdhd = full_box(b"mdhd", 0, struct.pack(">IIIIHH", 0, 0, timescale, 1001 * len(payloads), 0, 0))
    hdlr = full_box(b"hdlr", 0, struct.pack(">I", 0) + b"meta" + b"\0" * 12 + b"GoPro MET\0")
    stsd_entry = box(b"gpmd", b"\0" * 6 + struct.pack(">H", 1))
    stsd = full_box(b"stsd", 0, struct.pack(">I", 1) + stsd_entry)
    stts = full_box(b"stts", 0, struct.pack(">III", 1, len(payloads), 1001))
    stsc = full_box(b"stsc", 0, struct.pack(">IIII", 1, 1, 1, 1))
    stsz = full_box(b"stsz", 0, struct.pack(">II", 0, len(payloads)) +
                    b"".join(struct.pack(">I", len(p)) for p in payloads))
    stco = full_box(b"stco", 0, struct.pack(">I", len(offsets)) +
                    b"".join(struct.pack(">I", o) for o in offsets))
    stbl = box(b"stbl", stsd + stts + stsc + stsz + stco)
    minf = box(b"minf", full_box(b"gmhd", 0, b"") + stbl)
    mdia = box(b"mdia", mdhd + hdlr + minf)
    trak = box(b"trak", full_box(b"tkhd", 0, b"\0" * 80) + mdia)
    moov = box(b"moov", full_box(b"mvhd", 0, b"\0" * 96) + trak)
    return ftyp + mdat + moov

# ------------------------------------------------------------------------------ text files


def text_logs():
    csv = {
        "design.csv": "t,gx,gy,gz,ax,ay,az\n0,0.1,0.2,0.3,0,9.8,0\n0.005,0.1,0.2,0.3,0,9.8,0\n"
                      "0.01,0.2,0.1,0.0,0.1,9.7,0\n",
        "positions.csv": "0,0.1,0.2,0.3\n0.01,0.1,0.2,0.3\n0.02,0.1,0.2,0.3\n",
        "euroc.csv": "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
                     "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n"
                     "1403636579758555392,-0.09,0.13,0.08,9.4,-0.5,-3.4\n"
                     "1403636579763555584,-0.09,0.13,0.08,9.4,-0.5,-3.4\n",
        "rostopic.csv": "%time,field.header.seq,field.angular_velocity.x,field.angular_velocity.y,"
                        "field.angular_velocity.z\n1600000000000000000,1,0.1,0.2,0.3\n"
                        "1600000000005000000,2,0.1,0.2,0.3\n",
        "sensor_logger.csv": "time,seconds_elapsed,z,y,x\n1700000000000000000,0,0.1,0.2,0.3\n"
                             "1700000000010000000,0.01,0.1,0.2,0.3\n",
        "units_deg.csv": "time [s],gyro_x [deg/s],gyro_y [deg/s],gyro_z [deg/s]\n0,1,2,3\n"
                         "0.01,1,2,3\n",
    }
    android = {"android.txt": "1 100000000 0.1 9.8 0.2\n4 100000000 0.01 0.02 0.03\n"
                              "4 105000000 0.01 0.02 0.03\n2 105000000 10 20 30\n"
                              "4 110000000 0.02 0.01 0.0\n"}
    tsv = {"ns.tsv": "250285705039633\t0.28\t-0.18\t0.13\n250285709797133\t0.23\t-0.11\t0.10\n"
                     "250285714554633\t0.19\t-0.04\t0.07\n"}
    lai = {"gyro.txt": "-0.05 0.03 -0.007 -0.12 -0.09 -0.10 46807.16\n"
                       "-0.05 0.05 -0.013 -0.11 -0.08 -0.18 46807.17\n"
                       "-0.06 0.07 -0.004 -0.08 -0.09 -0.24 46807.18\n"}
    gcsv = {"basic.gcsv": "GYROFLOW IMU LOG\nversion,1.3\nid,logger\norientation,YxZ\n"
                          "frame_readout_time,15.23\nframe_readout_direction,0\ntscale,0.001\n"
                          "gscale,0.5\nascale,0.25\nmscale,1\nt,gx,gy,gz,ax,ay,az,mx,my,mz\n"
                          "0,2,4,6,4,8,12,1,1,1\n1,-2,0,2,0,0,40,1,1,1\n3,1,1,1,1,1,1,1,1,1\n",
            "camera.gcsv": "CAMERA IMU LOG\nversion,1.3\ntime,gx,gy,gz\n0,1,1,1\n5,1,1,1\n"}
    orientation = {
        "q.csv": "t,qw,qx,qy,qz\n0,1,0,0,0\n0.01,0.9999,0.01,0,0\n0.02,0.9996,0.02,0.01,0\n",
        "android.csv": "t,x,y,z,w\n0,0,0,0,1\n0.01,0.01,0,0,0.9999\n",
        "sensor_logger.csv": "time,seconds_elapsed,qz,qy,qx,qw,roll,pitch,yaw\n"
                             "1700000000000000000,0.0,0,0,0,1,0,0,0\n"
                             "1700000000010000000,0.01,0.5,0,0,0.8660254,0,0,0\n",
    }
    return {"csv": csv, "android": android, "tsv": tsv, "lai": lai, "gcsv": gcsv,
            "orientation_log": orientation}


def cameras():
    camera = {
        "demo.json": {"width": 600, "height": 400, "fx": 500, "readout_s": 0.02},
        "full.json": {"width": 1920, "height": 1080, "fx": 1558.7, "fy": 1558.7, "cx": 939.6,
                      "cy": 518.4, "readout_s": 0.0245, "time_offset_s": 0.022,
                      "imu_to_camera": [[0, 1, 0], [1, 0, 0], [0, 0, -1]]},
        "fisheye.json": {"width": 3840, "height": 2160, "fx": 1796, "fy": 1797, "cx": 1919,
                         "cy": 1063, "lens": {"model": "fisheye",
                                              "coeffs": [0.034, 0.067, -0.074, 0.029]}},
        "brown.json": {"width": 4000, "height": 3000, "fx": 3100, "cx": 2000, "cy": 1500,
                       "lens": {"model": "brown-conrady", "coeffs": [0.1, -0.2, 0.001, 0.002, 0.05]}},
    }
    lens = {
        "hero10.json": {"name": "GoPro_HERO10", "calib_dimension": {"w": 3840, "h": 2160},
                        "fisheye_params": {"RMS_error": 0.27, "camera_matrix": [
                            [1796.32, 0.0, 1919.37], [0.0, 1797.22, 1063.17], [0.0, 0.0, 1.0]],
                            "distortion_coeffs": [0.0342, 0.0677, -0.0741, 0.0299]},
                        "frame_readout_time": 8.5, "input_horizontal_stretch": 1.0,
                        "distortion_model": None},
        "standard.json": {"calib_dimension": {"w": 4000, "h": 3000}, "use_opencv_fisheye": False,
                          "fisheye_params": {}, "use_opencv_standard": True,
                          "calib_params": {"camera_matrix": [[3100, 0, 2000], [0, 3090, 1500],
                                                             [0, 0, 1]],
                                           "distortion_coeffs": [0.1, -0.2, 0.001, 0.002, 0.05]}},
        "project.gyroflow": {"version": 3, "calibration_data": {
            "calib_dimension": {"w": 1920, "h": 1080}, "fisheye_params": {
                "camera_matrix": [[870, 0, 960], [0, 870, 540], [0, 0, 1]],
                "distortion_coeffs": [0.01, 0.02, 0.0, 0.0]}}},
    }
    enc = lambda d: {k: json.dumps(v, indent=1).encode() for k, v in d.items()}
    return {"camera_json": enc(camera), "lens_profile": enc(lens)}


def kernel_field(tiles_x=2, tiles_y=1, size=3):
    header = {"format": "unshake-kernel-field", "version": 1, "width": 64, "height": 32,
              "tiles_x": tiles_x, "tiles_y": tiles_y, "kernel_width": size, "kernel_height": size,
              "dtype": "<f4", "shape": [tiles_y, tiles_x, size, size],
              "kernel_sizes": [[size, size]] * (tiles_x * tiles_y),
              "tile_centres_px": [[16 + 32 * x, 16] for x in range(tiles_x)]}
    kernel = [0.0] * (size * size)
    kernel[size * size // 2] = 1.0 if size == 1 else 0.5
    kernel[min(size * size // 2 + 1, size * size - 1)] += 0.0 if size == 1 else 0.5
    data = b"".join(struct.pack("<f", v) for _ in range(tiles_x * tiles_y) for v in kernel)
    return json.dumps(header).encode() + b"\n" + data


def small_files():
    return {
        "frame_times": {"unshake.csv": b"frame,exposure_start_s,exposure_s\n0,0.0,0.02\n1,0.033,0.02\n",
                        "images.txt": b"767700989000 20000000\n767734321000 20000000\n",
                        "android.csv": b"Timestamp[nanosec],fx[px],Exposure time[nanosec],"
                                       b"Frame readout time[nanosec]\n1560201774322,2943,240000000,"
                                       b"5628402\n1560441800624,2943,240000000,5628402\n"},
        "deepgyro": {"images.txt": b"767700989000 20000000\n767734321000 20000000\n",
                     "calibration.txt": b"scaling 0.5\nK_row0 1558.6 0 939.6\nK_row1 0 1558.6 518.4\n"
                                        b"K_row2 0 0 1\nRi_row0 0 1 0\nRi_row1 1 0 0\n"
                                        b"Ri_row2 0 0 1\ntr 0.0244944\ntd 0.022\n"},
        "depth_grid": {"grid.csv": b"2.5,3,4\n2,2.5,3\n", "one.csv": b"10\n",
                       "comments.csv": b"# depths in m\n1.5 1.5\n1.5 2\n"},
        "kernel_csv": {"box.csv": b"0,0,0\n1,1,1\n0,0,0\n", "dot.csv": b"1\n",
                       "float.csv": b"0.1 0.2 0.1\n0.2 0.4e-1 0.2\n0.1 0.2 0.1\n"},
        "kernel_png": {"k.png": png(5, 5, 8, 0), "k16.png": png(3, 3, 16, 0),
                       "krgb.png": png(3, 3, 8, 2)},
        "kernel_field": {"two.kfield": kernel_field(), "one.kfield": kernel_field(1, 1, 1)},
        "flutter_txt": {"raskar.txt": b"1010000111000001010000110011110111010111001001100111\n",
                        "bestseq.txt": b"31 21 0.1 123 1010000111000001010000110011110\n"},
        "flutter_json": {"8.json": json.dumps({"0": {"code": [[1, 1, 0, 1, 0, 0, 1, 1]],
                                                     "cost": 0.3, "weight": 5}}).encode()},
    }

# --------------------------------------------------------------------------- data folder

# target: [(path under the data folder, bytes or lines kept)]; ("lines", n) keeps n lines.
DATA = {
    "png": [("levin2009/kernels/levin_k1_f.png", None), ("lai2016/kernels/kernel_01.png", None),
            ("deepgyro/test_inputs/blurx/bridge.png", None), ("conventions/sharp.png", None)],
    "jpeg": [("demo_images/rocket.jpg", None)],  # the 1920x1080 photos decode at ~2 per second
    "photo_metadata": [("demo_images/rocket.jpg", None),
                       ("deepgyro/raw_shield_tablet/images/0001.jpg", None),
                       ("android_capture/video_frames/frame8.jpg", None)],
    "csv": [("conventions/imu.csv", ("lines", 60)), ("android_capture/gyro_accel.csv", ("lines", 60)),
            ("gopro_gpmf/derived_csv/karma_GYRO.csv", ("lines", 60))],
    "android": [("deepgyro/raw_shield_tablet/imu/imu.txt", ("lines", 80))],
    "tsv": [("phone_gyro/gyro_train.txt", ("lines", 60))],
    "lai": [("lai2016/gyro/gyro_01/gyro.txt", ("lines", 60))],
    "gpmf_payload": [("gopro_gpmf/hero5.raw", None), ("gopro_gpmf/hero6.raw", None),
                     ("gopro_gpmf/hero6+ble.raw", None), ("gopro_gpmf/karma.raw", None),
                     ("gopro_gpmf/Fusion.raw", None)],
    "frame_times": [("android_capture/movie_metadata.csv", None),
                    ("deepgyro/raw_shield_tablet/images/images.txt", None)],
    "deepgyro": [("deepgyro/raw_shield_tablet/calibration.txt", None)],
    "kernel_csv": [("levin2009/kernels/levin_k1_f.csv", None), ("lai2016/kernels/kernel_01.csv", None),
                   ("conventions/kernel_x40_y30.csv", None)],
    "kernel_png": [("levin2009/kernels/levin_k4_f.png", None), ("lai2016/kernels/kernel_02.png", None)],
    "flutter_txt": [("flutter_codes/raskar_search_program_outputs/BestSeq_n=31k=21T=62.txt", None)],
    "flutter_json": [("flutter_codes/jeweler_catalog/12.json", None)],
}


def from_data(data_dir, rel, keep):
    path = os.path.join(data_dir, rel)
    if not os.path.isfile(path):
        return None
    with open(path, "rb") as f:
        if keep is None:
            return f.read()
        return b"".join(f.readline() for _ in range(keep[1]))


def corpora(data_dir):
    seeds = {name: {} for name in
             ["png", "jpeg", "tiff", "pnm", "photo_metadata", "gpmf_payload", "gpmf_mp4",
              "imu_auto"]}
    for kind, files in images().items():
        seeds[kind].update(files)
    for kind, files in text_logs().items():
        seeds[kind] = {k: v.encode() for k, v in files.items()}
    seeds.update(cameras())
    seeds.update(small_files())
    seeds["photo_metadata"].update({"exif_less.png": png(4, 4, 8, 2)})
    seeds["gpmf_payload"].update({"scal1.raw": gpmf_payload(scal=(1,)),
                                  "scal3.raw": gpmf_payload(scal=(100, 200, 300)),
                                  "xzy.raw": gpmf_payload(orin=b"XzY")})
    seeds["gpmf_mp4"].update({"one.mp4": mp4([gpmf_payload()]),
                              "three.mp4": mp4([gpmf_payload(), gpmf_payload(12), gpmf_payload(4)])})
    for target, files in DATA.items():
        for rel in files:
            blob = from_data(data_dir, rel[0], rel[1])
            if blob is not None:
                seeds.setdefault(target, {})["data_" + os.path.basename(rel[0])] = blob
    # The hero5 payload in an MP4 of its own, where the data folder has it.
    hero5 = from_data(data_dir, "gopro_gpmf/hero5.raw", None)
    if hero5:
        seeds["gpmf_mp4"]["hero5.mp4"] = mp4([hero5, hero5])
    # Detection sees every format.
    for target in ["csv", "android", "tsv", "lai", "gcsv", "gpmf_payload", "gpmf_mp4",
                   "orientation_log"]:
        for name, blob in seeds[target].items():
            seeds["imu_auto"][target + "_" + name] = blob
    return seeds


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default=os.path.join(os.path.dirname(__file__), "../../shared/data"))
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    for target, files in corpora(args.data).items():
        folder = os.path.join(args.out, target)
        os.makedirs(folder, exist_ok=True)
        for name, blob in files.items():
            with open(os.path.join(folder, name), "wb") as f:
                f.write(blob)


if __name__ == "__main__":
    main()
