"""A zip of ``.npy`` members (what ``np.savez_compressed`` writes) with every member deflated in a thread.

zlib releases the GIL while it compresses, so all members are compressed at once, each in a
thread of its own, while ``zipfile`` writes the headers, sizes and CRCs itself from the same
bytes. Each stream is one ``zlib.compressobj`` fed the member's bytes in order, so the file is
byte for byte what the plain sequential writer with the same level gives. The output made
ahead of the writer is bounded, so a file of gigabytes is not held in memory.
"""
from __future__ import annotations

import threading
import zipfile
import zlib

import numpy as np

from lts2smv.pages import release, shared_map

# Deflated bytes held ahead of the writer, all members together. Enough for every member after the
# largest to be deflated on the other core meanwhile at (d), k = 4 (1.8 GB of streams after its
# transitions; docs/scale.md): with 256 MiB they waited, and writing took most of one core alone.
AHEAD = 2 << 30


class Converted:
    """An array stored as ``dtype``, converted a block of rows at a time (never copied whole)."""

    def __init__(self, array: np.ndarray, dtype, rows: int = 1 << 20):
        self.array, self.dtype, self.rows = array, np.dtype(dtype), rows

    def write_to(self, fid) -> None:
        shape = tuple(self.array.shape)
        np.lib.format.write_array_header_1_0(fid, {"descr": np.lib.format.dtype_to_descr(self.dtype), "fortran_order": False, "shape": shape})
        for lo in range(0, len(self.array), self.rows):
            block = self.array[lo:lo + self.rows]
            fid.write(np.ascontiguousarray(block, dtype=self.dtype).tobytes())
            release(block)


def _write(fid, member) -> None:
    if isinstance(member, Converted):
        member.write_to(fid)
    elif shared_map(member) is not None and member.flags.c_contiguous:  # a block at a time, its pages let go
        Converted(member, member.dtype).write_to(fid)
    else:
        np.lib.format.write_array(fid, np.asanyarray(member), allow_pickle=False)


class Ahead:
    """The deflated bytes made ahead of the writer, all members together, at most ``limit`` (the
    member being written is never held back: the writer drains it)."""

    def __init__(self, limit: int = AHEAD):
        self.limit, self.held, self.most = limit, 0, 0
        self.cond = threading.Condition()
        self.stopped = False


class _Job:
    """The deflate stream of one member's ``.npy`` bytes, made in a thread as far ahead as ``Ahead`` lets it.

    zipfile calls ``compress`` with the same bytes the thread deflates, in order: each call returns the
    stream made so far for at least those bytes, so what zipfile writes is the thread's stream.
    """

    def __init__(self, member, level: int, ahead: Ahead):
        self.member, self.ahead = member, ahead
        self.obj = zlib.compressobj(level, zlib.DEFLATED, -15)
        self.pieces: list[bytes] = []
        self.made = 0  # raw bytes deflated by the thread
        self.fed = 0  # raw bytes zipfile has passed to ``compress``
        self.current = self.done = self.last = False  # last: the writer waits for the end of the stream
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def write(self, data) -> int:  # the thread's file: deflate, then hold the output (or wait for room)
        size = len(memoryview(data).cast("B"))
        self._hold(self.obj.compress(data), size)
        return size

    def _hold(self, piece: bytes, size: int) -> None:
        ahead = self.ahead
        with ahead.cond:  # the member being written waits only while it is ahead of the writer
            while ahead.held >= ahead.limit and not ahead.stopped and not (self.current and (self.made < self.fed or self.last)):
                ahead.cond.wait()
            if ahead.stopped:
                raise _Stopped
            self.pieces.append(piece)
            self.made += size
            ahead.held += len(piece)
            ahead.most = max(ahead.most, ahead.held)
            ahead.cond.notify_all()

    def _run(self) -> None:
        try:
            _write(self, self.member)
            self._hold(self.obj.flush(), 0)
        except _Stopped:
            pass
        except BaseException as err:  # reported to the writer in compress() or flush()
            self._error = err
        finally:
            with self.ahead.cond:
                self.done = True
                self.ahead.cond.notify_all()

    def start_writing(self) -> None:
        with self.ahead.cond:
            self.current = True
            self.ahead.cond.notify_all()

    def _take(self, ready, fed: int = 0, last: bool = False) -> bytes:
        ahead = self.ahead
        with ahead.cond:
            self.fed += fed
            self.last = last
            ahead.cond.notify_all()
            while not ready() and not self.done:
                ahead.cond.wait()
            if self._error is not None:
                raise self._error
            data, self.pieces = b"".join(self.pieces), []
            ahead.held -= len(data)
            ahead.cond.notify_all()
        return data

    def compress(self, data) -> bytes:  # zipfile's compressor
        return self._take(lambda: self.made >= self.fed, len(memoryview(data).cast("B")))

    def flush(self) -> bytes:
        data = self._take(lambda: False, last=True)
        self._thread.join()
        return data


class _Stopped(Exception):
    """The writer gave up (an error, or an interrupt): a job waiting for room ends."""


def write_members(handle, members: dict, level: int = 1, ahead: Ahead | None = None) -> None:
    """Write every member (an array, or ``Converted``) as ``NAME.npy``, deflated at ``level``, in order.

    All members are deflated at once in threads, but the bytes made ahead of the one being written
    are bounded (``ahead``), so memory does not grow with the file.
    """
    ahead = ahead or Ahead()
    jobs = {name: _Job(m, level, ahead) for name, m in members.items()}
    try:
        with zipfile.ZipFile(handle, mode="w", compression=zipfile.ZIP_DEFLATED, compresslevel=level, allowZip64=True) as zf:
            for name, member in members.items():
                jobs[name].start_writing()
                with zf.open(name + ".npy", "w", force_zip64=True) as fid:
                    if getattr(fid, "_compressor", None) is not None:
                        fid._compressor = jobs[name]  # sizes and CRC from the bytes written; the stream is the job's
                    else:
                        jobs[name].flush()
                    _write(fid, member)
    finally:
        with ahead.cond:
            ahead.stopped = True
            ahead.cond.notify_all()
