"""A zip of ``.npy`` members (what ``np.savez_compressed`` writes) with every member deflated in a thread.

zlib releases the GIL while it compresses, so all members are compressed at once, each in a
thread of its own, while ``zipfile`` writes the headers, sizes and CRCs itself from the same
bytes. Each stream is one ``zlib.compressobj`` fed the member's bytes in order, so the file is
byte for byte what the plain sequential writer with the same level gives.
"""
from __future__ import annotations

import threading
import zipfile
import zlib

import numpy as np

from lts2smv.pages import release, shared_map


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


class _Sink:
    """A write-only file that feeds a compressor and keeps its output."""

    def __init__(self, level: int):
        self.obj = zlib.compressobj(level, zlib.DEFLATED, -15)
        self.out: list[bytes] = []

    def write(self, data) -> int:
        piece = self.obj.compress(data)
        if piece:
            self.out.append(piece)
        return len(memoryview(data).cast("B"))


class _Job:
    """The deflate stream of one member's ``.npy`` bytes, made in a thread."""

    def __init__(self, member, level: int):
        self.member, self.level = member, level
        self._data: bytes | None = None
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        try:
            sink = _Sink(self.level)
            _write(sink, self.member)
            sink.out.append(sink.obj.flush())
            self._data = b"".join(sink.out)
        except BaseException as err:  # reported to the writer in result()
            self._error = err

    def compress(self, data) -> bytes:  # zipfile's compressor: the output comes whole at flush
        return b""

    def flush(self) -> bytes:
        self._thread.join()
        if self._error is not None:
            raise self._error
        data, self._data = self._data, None
        return data


def write_members(handle, members: dict, level: int = 1) -> None:
    """Write every member (an array, or ``Converted``) as ``NAME.npy``, deflated at ``level``, in order."""
    jobs = {name: _Job(m, level) for name, m in members.items()}
    with zipfile.ZipFile(handle, mode="w", compression=zipfile.ZIP_DEFLATED, compresslevel=level, allowZip64=True) as zf:
        for name, member in members.items():
            with zf.open(name + ".npy", "w", force_zip64=True) as fid:
                if getattr(fid, "_compressor", None) is not None:
                    fid._compressor = jobs[name]  # sizes and CRC from the bytes written; the stream is the job's
                else:
                    jobs[name].flush()
                _write(fid, member)
