"""Every ttbot.msgs type encodes and decodes back equal, every channel carries its type over
memq://, and msgs/*.lcm and the channel list (ttbot._core.CHANNELS) agree.

The field list and the array sizes come from parsing msgs/*.lcm here, not from the generated
Python, so a generator that dropped or reordered a field would fail.
"""

import re
from pathlib import Path

import lcm
import pytest

from ttbot import _core, msgs

MSGS_DIR = Path(__file__).resolve().parents[2] / "msgs"
_FIELD = re.compile(r"^\s*(\w+)\s+(\w+)((?:\s*\[\s*\w+\s*\])*)\s*;", re.M)
_INT_RANGE = {"int8_t": 127, "int16_t": 32767, "int32_t": 2**31 - 1, "int64_t": 2**63 - 1,
              "byte": 255}


def parse_lcm(path):
    """{struct name: [(type, field, [dims])]} of one .lcm file; dims are ints or field names."""
    text = re.sub(r"//[^\n]*", "", path.read_text())
    structs = {}
    for name, body in re.findall(r"struct\s+(\w+)\s*\{(.*?)\}", text, re.S):
        fields = []
        for typ, field, dims in _FIELD.findall(body):
            if typ == "const":
                continue
            dim_list = [int(d) if d.isdigit() else d for d in re.findall(r"\[\s*(\w+)\s*\]", dims)]
            fields.append((typ, field, dim_list))
        structs[name] = fields
    return structs


SPECS = {}
for _f in sorted(MSGS_DIR.glob("*.lcm")):
    SPECS.update(parse_lcm(_f))


def _scalar(typ, seed):
    """A non-default value of an LCM primitive type, different for every seed."""
    if typ in _INT_RANGE:
        return (seed * 37 + 5) % _INT_RANGE[typ] + 1
    if typ in ("double", "float"):
        return 0.5 + seed * 1.25  # exact in float32 too
    if typ == "boolean":
        return True
    if typ == "string":
        return f"s{seed}-ä"  # non-ASCII: strings travel as UTF-8
    raise AssertionError(f"unsupported LCM type {typ}")


def filled(type_name, n_var=3):
    """An instance of ttbot.msgs.<type_name> with every field non-default; variable-length
    arrays get `n_var` elements and their count field is set to match."""
    fields = SPECS[type_name]
    msg = getattr(msgs, type_name)()
    counts = {d for _, _, dims in fields for d in dims if isinstance(d, str)}
    for i, (typ, field, dims) in enumerate(fields):
        if field in counts:
            setattr(msg, field, n_var)
        elif not dims:
            setattr(msg, field, _scalar(typ, i))
        else:
            sizes = [n_var if isinstance(d, str) else d for d in dims]
            setattr(msg, field, _array(typ, sizes, 10 * i))
    return msg


def _array(typ, sizes, seed):
    """Nested lists of the given sizes (row-major, as lcm-gen's Python holds N-D arrays)."""
    if len(sizes) == 1:
        return [_scalar(typ, seed + k) for k in range(sizes[0])]
    return [_array(typ, sizes[1:], seed + 100 * k) for k in range(sizes[0])]


def _lists(v):
    return [_lists(x) for x in v] if isinstance(v, (list, tuple)) else v  # decode gives tuples


def assert_equal_fields(type_name, got, want):
    for _, field, dims in SPECS[type_name]:
        g, w = getattr(got, field), getattr(want, field)
        if dims:
            g, w = _lists(g), _lists(w)
        assert g == w, f"{type_name}.{field}: decoded {g!r}, sent {w!r}"


TYPES = sorted(SPECS)


def test_lcm_files_parsed():
    assert len(TYPES) >= 11, TYPES
    for name, fields in SPECS.items():
        assert fields[0][:2] == ("int64_t", "utime"), f"{name} must start with int64_t utime"


@pytest.mark.parametrize("type_name", TYPES)
def test_generated_fields_match_lcm_file(type_name):
    cls = getattr(msgs, type_name)
    assert list(cls.__slots__) == [f for _, f, _ in SPECS[type_name]]


@pytest.mark.parametrize("type_name", TYPES)
def test_encode_decode_equal(type_name):
    cls = getattr(msgs, type_name)
    msg = filled(type_name)
    data = msg.encode()
    assert data != cls().encode(), "the filled message must differ from the default one"
    assert_equal_fields(type_name, cls.decode(data), msg)


@pytest.mark.parametrize("type_name", TYPES)
def test_decode_rejects_other_types(type_name):
    cls = getattr(msgs, type_name)
    other = next(t for t in TYPES if t != type_name)
    with pytest.raises(ValueError):
        cls.decode(filled(other).encode())


@pytest.mark.parametrize("channel", sorted(_core.CHANNELS))
def test_memq_publish_subscribe(channel):
    type_name, _ = _core.CHANNELS[channel]
    cls = getattr(msgs, type_name)
    lc = lcm.LCM("memq://")
    got = []
    lc.subscribe(channel, lambda ch, data: got.append((ch, data)))
    msg = filled(type_name)
    lc.publish(channel, msg.encode())
    while lc.handle_timeout(0) > 0:  # memq delivers on handle; 0 ms never blocks
        pass
    assert [ch for ch, _ in got] == [channel]
    assert_equal_fields(type_name, cls.decode(got[0][1]), msg)


def test_every_type_has_a_channel():
    used = {t for t, _ in _core.CHANNELS.values()}
    assert set(TYPES) - used == set(), "message types no channel carries"


def test_every_channel_type_exists():
    for channel, (type_name, what) in _core.CHANNELS.items():
        assert channel.startswith("TT_"), channel
        assert type_name in SPECS, f"{channel}: type {type_name} is not in msgs/*.lcm"
        assert what, f"{channel}: no description"
