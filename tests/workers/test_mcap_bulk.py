"""``add_messages`` writes the bytes ``Writer.add_message`` writes, chunk flushes included."""

from __future__ import annotations

import io

import pytest
from mcap.writer import CompressionType, Writer

from workers import mcap_bulk
from workers.mcap_log import iter_messages


def _file(add: str, chunk_size: int) -> bytes:
    buf = io.BytesIO()
    writer = Writer(buf, chunk_size=chunk_size, compression=CompressionType.ZSTD)
    writer.start(profile="", library="test")
    schema = writer.register_schema("s", "jsonschema", b"{}")
    channels = [writer.register_channel(f"/c{i}", "json", schema) for i in range(3)]
    # Out-of-order and repeated times, channels first seen mid-chunk, payloads of many sizes.
    messages = [(channels[(i * 7) % 3 if i > 5 else 0], (i * 37) % 50 * 1000 + (i % 4), f'{{"i": {i}, "x": "{"y" * (i % 90)}"}}'.encode())
                for i in range(400)]
    if add == "bulk":
        mcap_bulk.add_messages(writer, messages)
    else:
        for channel, t, data in messages:
            writer.add_message(channel, t, data, t)
    writer.add_message(channels[2], 5, b'{"last": 1}', 5)  # the writer's own path after the bulk one
    writer.finish()
    return buf.getvalue()


@pytest.mark.parametrize("chunk_size", [1024 * 1024, 2000])
def test_add_messages_gives_add_message_bytes(chunk_size: int) -> None:
    expected = _file("one", chunk_size)
    got = _file("bulk", chunk_size)
    assert got == expected
    assert len(list(iter_messages(got))) == 401


def test_an_unknown_mcap_version_falls_back_to_add_message(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(mcap_bulk, "KNOWN_VERSION", "0.0.0")
    assert mcap_bulk._internals(Writer(io.BytesIO())) is None
    assert _file("bulk", 2000) == _file("one", 2000)
