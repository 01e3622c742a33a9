"""Writers of small camera files for the reader tests (formats whose libraries only read).

``write_cine`` packs a minimal uncompressed monochrome Phantom CINE file with the field
tables of PIMS' own reader (header, bitmap info, setup, tagged time/exposure blocks, image
offsets, images stored bottom-up as Phantom does).  ``write_cihx`` writes the XML header of a
Photron recording with the fields pyMRAW reads; ``write_mraw12`` packs 12-bit data.
"""

import struct

import numpy as np
from pims import cine


def _pack(fields, values):
    out = b""
    for name, fmt in fields:
        st = struct.Struct("<" + fmt)
        v = values.get(name)
        if v is None:
            v = tuple(b"" if c == "s" else 0 for c in _codes(fmt))
        elif not isinstance(v, tuple):
            v = (v,)
        out += st.pack(*v)
    return out


def _codes(fmt):
    st = struct.Struct("<" + fmt)
    return ["s" if "s" in fmt else "n"] * len(st.unpack(b"\0" * st.size))


def write_cine(path, frames, fps):
    frames = np.asarray(frames)
    n, h, w = frames.shape
    bits = 8 if frames.dtype == np.uint8 else 16
    setup_probe = _pack(cine.SETUP_FIELDS, {})
    setup_len = len(setup_probe)
    off_bitmap = 44
    off_setup = off_bitmap + 40
    setup = _pack(
        cine.SETUP_FIELDS,
        {
            "frame_rate": int(fps),
            "frame_rate_16": int(fps) & 0xFFFF,
            "software_version": 10000,
            "cfa": 0,
            "length": setup_len & 0xFFFF,
            "tone_points": 0,
        },
    )
    tag_time = struct.pack("<IHH", 8 + 8 * n, 1002, 1) + b"".join(
        struct.pack("<Q", ((1_700_000_000 << 32) + int(i / fps * 2**32))) for i in range(n)
    )
    tag_exp = struct.pack("<IHH", 8 + 4 * n, 1003, 0) + b"".join(
        struct.pack("<I", int(0.5 / fps * 2**32)) for _ in range(n)
    )
    off_offsets = off_setup + setup_len + len(tag_time) + len(tag_exp)
    first_image = off_offsets + 8 * n
    size = h * w * bits // 8
    images, offsets = b"", []
    for i in range(n):
        offsets.append(first_image + len(images))
        data = np.ascontiguousarray(frames[i][::-1]).astype("<u1" if bits == 8 else "<u2")
        images += struct.pack("<II", 8, size) + data.tobytes()
    header = _pack(
        cine.HEADER_FIELDS,
        {
            "type": b"CI",
            "header_size": 44,
            "version": 1,
            "total_image_count": n,
            "image_count": n,
            "off_image_header": off_bitmap,
            "off_setup": off_setup,
            "off_image_offsets": off_offsets,
            "trigger_time": 1_700_000_000 << 32,
        },
    )
    bitmap = _pack(
        cine.BITMAP_INFO_FIELDS,
        {
            "bi_size": 40,
            "bi_width": w,
            "bi_height": h,
            "bi_planes": 1,
            "bi_bit_count": bits,
            "bi_image_size": size,
        },
    )
    offs = b"".join(struct.pack("<Q", o) for o in offsets)
    with open(path, "wb") as fh:
        fh.write(header + bitmap + setup + tag_time + tag_exp + offs + images)
    return path


CIHX = """<?xml version="1.0" encoding="UTF-8" standalone="yes"?>
<cih>
<fileInfo><date>2026/12/15</date></fileInfo>
<deviceInfo><deviceName>FASTCAM test</deviceName></deviceInfo>
<recordInfo><recordRate>{fps}</recordRate><shutterSpeed>{shutter}</shutterSpeed></recordInfo>
<frameInfo><totalFrame>{n}</totalFrame><recordedFrame>{n}</recordedFrame></frameInfo>
<imageDataInfo>
<resolution><width>{w}</width><height>{h}</height></resolution>
<effectiveBit><depth>{eff}</depth><side>Lower</side></effectiveBit>
<colorInfo><type>Mono</type><bit>{bits}</bit></colorInfo>
</imageDataInfo>
<imageFileInfo><fileFormat>MRaw</fileFormat></imageFileInfo>
<basicInfo><comment>wetgranular test</comment></basicInfo>
</cih>
"""


def write_cihx(path, n, h, w, bits, fps):
    eff = 12 if bits >= 12 else bits
    path.write_text(CIHX.format(fps=fps, shutter=0.5 / fps, n=n, w=w, h=h, eff=eff, bits=bits))
    return path


def pack12(frames):
    """Pack uint16 values < 4096 two pixels in three bytes, high nibble first."""
    v = np.asarray(frames, dtype=np.uint16).reshape(-1, 2)
    a, b = v[:, 0], v[:, 1]
    out = np.empty((v.shape[0], 3), dtype=np.uint8)
    out[:, 0] = a >> 4
    out[:, 1] = ((a & 0x0F) << 4) | (b >> 8)
    out[:, 2] = b & 0xFF
    return out.tobytes()
