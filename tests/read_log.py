"""Reads a splashdown MCAP log with the `mcap` and `mcap-protobuf-support` packages and
checks it against its own lossless checkpoint: the last point-cloud frame must hold the
very values of the last checkpoint (bitwise for f32 logs, whose checkpoint stores each f32
exactly as f64). Prints one summary line; exits non-zero on any mismatch."""

import json
import struct
import sys

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory


def main(path):
    frames, stats, checkpoints = [], [], []
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages(
            topics=["/fluid/particles"]
        ):
            assert schema.name == "foxglove.PointCloud", schema.name
            frames.append((message.log_time, decoded))
        f.seek(0)
        reader = make_reader(f)
        for schema, channel, message in reader.iter_messages(topics=["/stats", "/checkpoint"]):
            if channel.topic == "/stats":
                assert channel.message_encoding == "json"
                stats.append(json.loads(message.data))
            else:
                assert channel.message_encoding == "splashdown.checkpoint.v1"
                checkpoints.append((message.log_time, message.data))
    assert frames, "no point-cloud frames"
    assert stats and all("fluid_boundary_pairs" in s for s in stats), "stats do not decode"
    assert checkpoints, "no checkpoint"

    t_frame, cloud = frames[-1]
    t_ckpt, data = checkpoints[-1]
    assert t_frame == t_ckpt, (t_frame, t_ckpt)
    end = data.index(b"\n")
    header = json.loads(data[:end])
    dim, n = header["dimension"], header["fluid"]
    arrays = data[end + 1 :]
    doubles = struct.unpack_from("<%dd" % (2 * n * dim), arrays)
    positions, velocities = doubles[: n * dim], doubles[n * dim :]

    fields = {f.name: (f.offset, f.type) for f in cloud.fields}
    kind = {7: ("f", 4), 8: ("d", 8)}
    stride = cloud.point_stride
    raw = cloud.data
    assert len(raw) == n * stride, (len(raw), n, stride)
    axes = "xyz"[:dim]
    for a, axis in enumerate(axes):
        for name, source in ((axis, positions), ("v" + axis, velocities)):
            off, t = fields[name]
            code, size = kind[t]
            col = [struct.unpack_from("<" + code, raw, i * stride + off)[0] for i in range(n)]
            want = [source[i * dim + a] for i in range(n)]
            if code == "f":
                # The f32 value the simulator held, widened to f64: compare bit patterns.
                want = [struct.unpack("<f", struct.pack("<f", w))[0] for w in want]
                assert all(struct.pack("<f", c) == struct.pack("<f", w) for c, w in zip(col, want)), name
            else:
                assert col == want, name
    for name in ("density", "pressure", "id"):
        assert name in fields, name
    off, t = fields["id"]
    assert t == 5, "id is a UINT32 field"
    ids = [struct.unpack_from("<I", raw, i * stride + off)[0] for i in range(n)]
    assert len(set(ids)) == n, "particle ids are unique"
    print(f"ok: {len(frames)} frames, {len(stats)} stats, {len(checkpoints)} checkpoints, {n} particles, "
          f"fields {sorted(fields)}, {'f32' if fields['x'][1] == 7 else 'f64'}")


if __name__ == "__main__":
    main(sys.argv[1])
