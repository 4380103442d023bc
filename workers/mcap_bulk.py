"""Many MCAP messages added to a chunked ``mcap.writer.Writer`` in one Python loop.

``Writer.add_message`` costs about 4 us a message (a ``Message`` record object, six
small ``write`` calls, a seek back to patch the length); a trial log adds two per kept
step when it closes. :func:`add_messages` writes the very same bytes and keeps the very
same bookkeeping (file statistics, the chunk's time range and message index, the
chunk-size flush) with one ``struct.pack`` and one ``write`` a message. It reaches into
the writer's private state, so it does so only for the mcap version it was written
against (``KNOWN_VERSION``, pinned in requirements.lock) and otherwise falls back to
``add_message``; ``tests/workers/test_mcap_bulk.py`` compares the bytes of both.
"""

from __future__ import annotations

import struct
from collections.abc import Iterable
from typing import Any

KNOWN_VERSION = "1.6.0"
# opcode, record length, channel id, sequence, log time, publish time (mcap's Message record)
_HEADER = struct.Struct("<BQHIQQ")
_MESSAGE_OPCODE = 0x05
_FIXED_LEN = 2 + 4 + 8 + 8  # the header fields after the record length


def _internals(writer: Any) -> tuple[Any, Any, int] | None:
    """The writer's chunk builder, statistics and chunk size, where this module knows them."""
    import mcap

    if getattr(mcap, "__version__", None) != KNOWN_VERSION:
        return None
    builder = getattr(writer, "_Writer__chunk_builder", None)
    stats = getattr(writer, "_Writer__statistics", None)
    size = getattr(writer, "_Writer__chunk_size", None)
    if builder is None or stats is None or not isinstance(size, int):
        return None
    return builder, stats, size


def add_messages(writer: Any, messages: Iterable[tuple[int, int, bytes]]) -> None:
    """``writer.add_message(channel, t, data, t)`` for each ``(channel, t, data)``, in order."""
    internals = _internals(writer)
    if internals is None:
        for channel, t, data in messages:
            writer.add_message(channel, t, data, t)
        return
    from mcap.records import MessageIndex

    builder, stats, chunk_size = internals
    counts = stats.channel_message_counts
    indices = builder.message_indices
    buf = builder.record_writer._buffer
    pack, write, tell = _HEADER.pack, buf.write, buf.tell
    for channel, t, data in messages:
        # Writer.add_message: the file's statistics
        stats.message_start_time = t if stats.message_count == 0 else min(t, stats.message_start_time)
        stats.message_end_time = max(t, stats.message_end_time)
        counts[channel] += 1
        stats.message_count += 1
        # ChunkBuilder.add_message: the chunk's time range and message index, then the record
        builder.message_start_time = t if builder.num_messages == 0 else min(builder.message_start_time, t)
        builder.message_end_time = max(builder.message_end_time, t)
        index = indices.get(channel)
        if index is None:
            index = indices[channel] = MessageIndex(channel_id=channel, records=[])
        offset = tell()
        index.records.append((t, offset))
        builder.num_messages += 1
        write(pack(_MESSAGE_OPCODE, _FIXED_LEN + len(data), channel, 0, t, t))
        write(data)
        if offset + 9 + _FIXED_LEN + len(data) > chunk_size:  # Writer.__maybe_finalize_chunk
            writer._Writer__finalize_chunk()
            buf = builder.record_writer._buffer  # the builder starts a fresh buffer
            write, tell = buf.write, buf.tell
