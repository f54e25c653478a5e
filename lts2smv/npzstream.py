"""The zip ``np.savez_compressed`` writes, with every member's deflate stream made in a thread.

zlib releases the GIL while it compresses, so a member's deflate stream can be made in a thread
while Python prepares the next piece of text, and the array members can be compressed while the
header is. Each stream is fed exactly the bytes, in order, that ``zipfile`` would feed its own
compressor (one ``zlib.compressobj`` with zipfile's parameters per member), so the output of
every member, and so the file, is byte for byte what the plain sequential writer gives;
``zipfile`` still writes every header, size and CRC itself.
"""
from __future__ import annotations

import queue
import threading
import zipfile
import zlib
from typing import Iterable

import numpy as np


def _compressobj():
    """What ``zipfile`` uses for ZIP_DEFLATED at its default level."""
    return zlib.compressobj(zlib.Z_DEFAULT_COMPRESSION, zlib.DEFLATED, -15)


class _ThreadDeflate:
    """A deflate stream made in its own thread; input queued in order, output kept in order."""

    def __init__(self, depth: int = 4):
        self._obj = _compressobj()
        self._in: queue.Queue = queue.Queue(maxsize=depth)
        self._out: list[bytes] = []
        self._lock = threading.Lock()
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        try:
            while True:
                data = self._in.get()
                if data is None:
                    piece = self._obj.flush()
                else:
                    piece = self._obj.compress(data)
                if piece:
                    with self._lock:
                        self._out.append(piece)
                if data is None:
                    return
        except BaseException as err:  # reported to the writer in take/finish
            self._error = err

    def put(self, data) -> None:
        if self._error is not None:
            raise self._error
        self._in.put(data if isinstance(data, bytes) else bytes(data))

    def take(self) -> bytes:
        """The output made so far (and not taken before)."""
        with self._lock:
            out, self._out = self._out, []
        return b"".join(out)

    def finish(self) -> bytes:
        """Ends the stream; the rest of its output."""
        self._in.put(None)
        self._thread.join()
        if self._error is not None:
            raise self._error
        return self.take()


class _Feed:
    """Stands in for zipfile's compressor of one member: hands the data to a thread's stream."""

    def __init__(self, stream: _ThreadDeflate):
        self.stream = stream

    def compress(self, data) -> bytes:
        self.stream.put(data)
        return self.stream.take()

    def flush(self) -> bytes:
        return self.stream.finish()


class _Ready:
    """Stands in for zipfile's compressor of a member compressed beforehand: its whole output at flush."""

    def __init__(self, job: "_ArrayJob"):
        self.job = job

    def compress(self, data) -> bytes:
        return b""

    def flush(self) -> bytes:
        return self.job.result()


class _Sink:
    """A write-only file for ``np.lib.format.write_array`` that feeds a compressor."""

    def __init__(self, obj):
        self.obj = obj
        self.out: list[bytes] = []

    def write(self, data) -> int:
        piece = self.obj.compress(data)
        if piece:
            self.out.append(piece)
        return len(memoryview(data).cast("B"))


class _ArrayJob:
    """The deflate stream of one array's ``.npy`` bytes, made in a thread."""

    def __init__(self, array: np.ndarray):
        self.array = array
        self._data: bytes | None = None
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, daemon=True)

    def start(self) -> "_ArrayJob":
        self._thread.start()
        return self

    def _run(self) -> None:
        try:
            sink = _Sink(_compressobj())
            np.lib.format.write_array(sink, self.array)
            sink.out.append(sink.obj.flush())
            self._data = b"".join(sink.out)
        except BaseException as err:
            self._error = err

    def result(self) -> bytes:
        self._thread.join()
        if self._error is not None:
            raise self._error
        data, self._data = self._data, None
        return data


def _swap(fid, compressor) -> bool:
    """Give an open zip member our compressor; False (nothing changed) if zipfile has no such hook."""
    if getattr(fid, "_compressor", None) is None:
        return False
    fid._compressor = compressor
    return True


def write_members(handle, header_size: int, header_chunks: Iterable[bytes], arrays: dict[str, np.ndarray]) -> None:
    """Write ``header.npy`` (a uint8 array of ``header_size`` bytes streamed from ``header_chunks``)
    and the arrays as ``NAME.npy``: the zip ``np.savez_compressed`` writes for them, members
    compressed concurrently."""
    arrays = {name: np.asanyarray(a) for name, a in arrays.items()}
    jobs: dict[str, _ArrayJob] = {}
    started = False
    with zipfile.ZipFile(handle, mode="w", compression=zipfile.ZIP_DEFLATED, allowZip64=True) as zf:
        with zf.open("header.npy", "w", force_zip64=True) as fid:
            threaded = _swap(fid, _Feed(_ThreadDeflate()))
            if threaded:
                jobs = {name: _ArrayJob(a).start() for name, a in arrays.items()}
                started = True
            np.lib.format.write_array_header_1_0(fid, {"descr": "|u1", "fortran_order": False, "shape": (header_size,)})
            written = 0
            for chunk in header_chunks:
                fid.write(chunk)
                written += len(chunk)
            if written != header_size:
                raise ValueError(f"header text of {written} bytes, {header_size} announced")
        for name, array in arrays.items():
            with zf.open(name + ".npy", "w", force_zip64=True) as fid:
                if started and _swap(fid, _Ready(jobs[name])):
                    np.lib.format.write_array(fid, array)  # sizes and CRC only; the deflate stream is the job's
                else:
                    np.lib.format.write_array(fid, array)
