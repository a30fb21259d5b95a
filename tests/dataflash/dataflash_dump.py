#!/usr/bin/env python3
"""An independent DataFlash (.BIN) decoder for plumb's tests, written from the format as
ArduPilot documents it (libraries/AP_Logger/LogStructure.h; ardupilot.org "Downloading and
Analyzing Data Logs"), not from plumb's C++.

Every message is 0xA3 0x95, a type byte and a payload laid out by an FMT message (type 128:
type u8, length u8 counting the 3 header bytes, name char[4], format char[16], labels
char[64]). Prints each IMU, ACC, GYR, MAG (numbered names too) and PARM message as one line:
the message name, then label=value for every field, floats by repr() of the exact value (a
float32 widened to a double), integers as integers, text as it is. Bytes that are not a
message header are skipped to the next one, as the format's readers do.

usage: dataflash_dump.py FILE
"""

import re
import struct
import sys

HEAD = b"\xa3\x95"
FMT_TYPE = 128
FMT_LENGTH = 89

# Format character -> (struct code, multiplier applied to the stored value).
CODES = {
    "b": ("b", None), "B": ("B", None), "M": ("B", None),
    "h": ("h", None), "H": ("H", None),
    "i": ("i", None), "I": ("I", None),
    "f": ("f", None), "d": ("d", None),
    "q": ("q", None), "Q": ("Q", None),
    "n": ("4s", None), "N": ("16s", None), "Z": ("64s", None),
    "c": ("h", 0.01), "C": ("H", 0.01), "e": ("i", 0.01), "E": ("I", 0.01),
    "L": ("i", 1e-7), "a": ("32h", None),
}

SENSOR = re.compile(r"^(IMU[23]?|ACC[123]?|GYR[123]?|MAG[23]?|PARM)$")


def text(b):
    return b.split(b"\0", 1)[0].decode("ascii", "replace")


def value(v, code):
    if isinstance(v, bytes):
        return text(v)
    if isinstance(v, float):
        return repr(v)
    if code in CODES and CODES[code][1] is not None:
        return repr(v * CODES[code][1])
    return str(v)


def main(path):
    data = open(path, "rb").read()
    formats = {}
    pos = 0
    out = []
    while pos + 3 <= len(data):
        if data[pos:pos + 2] != HEAD:
            nxt = data.find(HEAD, pos + 1)
            if nxt < 0:
                break
            pos = nxt
            continue
        kind = data[pos + 2]
        if kind == FMT_TYPE:
            if pos + FMT_LENGTH > len(data):
                break
            t, length, name, fmt, labels = struct.unpack_from("<BB4s16s64s", data, pos + 3)
            fmt = text(fmt)
            fields, offset = [], 0
            for c in fmt:
                s = struct.Struct("<" + CODES[c][0])
                fields.append((c, s, offset))
                offset += s.size
            formats[t] = (text(name), text(labels).split(","), length, fields)
            pos += FMT_LENGTH
            continue
        if kind not in formats:
            nxt = data.find(HEAD, pos + 1)
            if nxt < 0:
                break
            pos = nxt
            continue
        name, labels, length, fields = formats[kind]
        if pos + length > len(data):
            break
        start = pos + 3
        pos += length
        if not SENSOR.match(name):
            continue
        shown = []
        for label, (c, s, offset) in zip(labels, fields):
            v = s.unpack_from(data, start + offset)
            shown.append(f"{label}={value(v[0], c) if len(v) == 1 else ','.join(map(str, v))}")
        out.append(name + " " + " ".join(shown))
    sys.stdout.write("\n".join(out) + ("\n" if out else ""))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
