"""Read rosbag2 bags (split or not) into deserialised rosbags messages.

Messages come out in timestamp order across all split files; messages with
equal timestamps keep their write order (file order, then order within a file).
Only the split files listed in ``metadata.yaml`` are read: anything a killed
recorder left behind (see :mod:`hdd_sim_ros.bag.writer`) is ignored and
reported by :func:`recover_note`.

No rclpy here: deserialisation uses a rosbags typestore (ROS 2 Jazzy), extended
with the definitions stored in the bag for any type it does not know.
"""
from __future__ import annotations

import heapq
import logging
import os
import socket
from pathlib import Path, PurePath

import yaml
from rosbags.interfaces import MessageDefinitionFormat
from rosbags.rosbag2 import Reader, ReaderError
from rosbags.serde import SerdeError
from rosbags.typesys import Stores, get_types_from_idl, get_types_from_msg, get_typestore

from .writer import IN_PROGRESS_DIRNAME, METADATA_NAME, METADATA_TMP_NAME, OWNER_NAME

LOG = logging.getLogger(__name__)

STORAGE_SUFFIXES = (".mcap", ".db3")


class BagReadError(ValueError):
    """A bag is missing, unreadable, or asked for something it does not hold."""


def _metadata(path: Path) -> dict:
    """The ``rosbag2_bagfile_information`` mapping of a bag folder."""
    meta_path = path / METADATA_NAME
    try:
        loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
        data = yaml.load(meta_path.read_text(encoding="utf8"), Loader=loader)
        info = data["rosbag2_bagfile_information"]
        info["relative_file_paths"]  # noqa: B018 - presence check
        return info
    except (OSError, yaml.YAMLError, TypeError, KeyError) as err:
        raise BagReadError(
            f"cannot read bag metadata {str(meta_path)!r}: {err}; "
            "is this a rosbag2 bag folder written completely?"
        ) from err


def recover_note(path) -> str | None:
    """Describe leftovers of an unfinished recording in a bag folder.

    Parameters
    ----------
    path : str or os.PathLike
        Bag folder.

    Returns
    -------
    str or None
        A human-readable note naming the unfinished split folders / unlisted
        storage files that readers ignore, or None when the folder is clean.
        Those leftovers come from a recorder that was killed before closing; the
        messages in them (at most one split's worth) are not part of the bag.
        A bag still being recorded by a live process on this host is not
        reported (its open split is simply not published yet).
    """
    path = Path(path)
    if not path.is_dir():
        return None
    listed: set[str] = set()
    if (path / METADATA_NAME).is_file():
        try:
            listed = {PurePath(x).name for x in _metadata(path)["relative_file_paths"]}
        except BagReadError:
            listed = set()
    return _leftover_note(path, listed)


def _live_recorder(scratch: Path) -> int | None:
    """PID of the process recording into this bag if it runs on this host, else None."""
    try:
        pid_text, host = (scratch / OWNER_NAME).read_text().split()
        pid = int(pid_text)
    except (OSError, ValueError):
        return None
    if host != socket.gethostname():
        return None
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return None
    except PermissionError:
        return pid
    return pid


def _leftover_note(path: Path, listed: set[str]) -> str | None:
    leftovers: list[str] = []
    scratch = path / IN_PROGRESS_DIRNAME
    if scratch.is_dir():
        pid = _live_recorder(scratch)
        if pid is not None:
            LOG.debug("bag %s is being recorded by pid %d: its open split is not read yet",
                      path, pid)
            return None
        leftovers += sorted(str(p) for p in scratch.iterdir() if p.name != OWNER_NAME)
    leftovers += sorted(
        str(p) for p in path.iterdir()
        if p.is_file() and p.suffix in STORAGE_SUFFIXES and p.name not in listed
    )
    if (path / METADATA_TMP_NAME).exists():
        leftovers.append(str(path / METADATA_TMP_NAME))
    if not leftovers:
        return None
    return (
        f"bag {str(path)!r} holds leftovers of an unfinished recording (recorder killed "
        f"before close?), ignored by the reader: {', '.join(leftovers)}; the bag holds "
        "every closed split. Delete the leftovers once you no longer need them."
    )


def _register_bag_types(typestore, connections) -> None:
    """Add message types the typestore lacks from the definitions stored in the bag."""
    missing = {c.msgtype: c for c in connections if c.msgtype not in typestore.fielddefs}
    types: dict = {}
    for msgtype, conn in missing.items():
        fmt, text = conn.msgdef.format, conn.msgdef.data
        if fmt == MessageDefinitionFormat.MSG and text:
            types.update(get_types_from_msg(text, msgtype))
        elif fmt == MessageDefinitionFormat.IDL and text:
            sep = "=" * 80 + "\n"
            for block in text.split(sep)[1:] if text.startswith(f"{sep}IDL: ") else [text]:
                idl = block.split("\n", 1)[1] if block.startswith("IDL: ") else block
                types.update(get_types_from_idl(idl))
    if types:
        typestore.register(types)


def _deserialize_ignoring_tail(typestore, data, msgtype):
    """CDR-decode a message that is followed by extra bytes.

    ``rclpy.serialization.serialize_message`` (Fast DDS type support) may
    return a buffer a few bytes longer than the message (e.g. 8 for a
    JointState); rosbags rejects more than 3 bytes of tail as a size mismatch,
    while ROS 2 itself ignores them. Decode with the type's own CDR function
    and drop the tail.
    """
    raw = memoryview(data)
    if len(raw) < 4 or bytes(raw[:2]) not in (b"\x00\x00", b"\x00\x01"):
        raise SerdeError("invalid or unsupported CDR encapsulation")
    msgdef = typestore.get_msgdef(msgtype)
    decode = msgdef.deserialize_cdr_le if raw[1] else msgdef.deserialize_cdr_be
    message, _end = decode(raw[4:], 0, msgdef.cls, typestore)
    return message


class Bag:
    """An open rosbag2 bag folder (use :func:`open_bag`).

    Attributes
    ----------
    path : pathlib.Path
        Bag folder.
    files : list of pathlib.Path
        Split storage files read, in the order listed by ``metadata.yaml``.
    """

    def __init__(self, path, typestore=None) -> None:
        self.path = Path(path)
        self._typestore = typestore if typestore is not None else get_typestore(Stores.ROS2_JAZZY)
        if not self.path.exists():
            raise BagReadError(f"no bag at {str(self.path)!r}: check the path")
        if self.path.is_dir():
            if not (self.path / METADATA_NAME).is_file():
                note = recover_note(self.path)
                raise BagReadError(
                    f"{str(self.path)!r} is not a rosbag2 bag folder (no {METADATA_NAME})"
                    + (f"; {note}" if note else "; pass the folder holding metadata.yaml")
                )
            info = _metadata(self.path)
            listed = {PurePath(x).name for x in info["relative_file_paths"]}
            if note := _leftover_note(self.path, listed):
                LOG.warning("%s", note)
            self._init_from_metadata(info)
        else:
            self._init_from_file()
        self._closed = False

    def _init_from_metadata(self, info: dict) -> None:
        """Check a bag folder's metadata without opening every split file.

        (rosbags' directory reader opens all splits at once; a long recording
        may hold more splits than the process may open files.)
        """
        where = str(self.path / METADATA_NAME)
        try:
            version = int(info["version"])
            storage_id = info["storage_identifier"]
            self.files = [self.path / PurePath(x).name for x in info["relative_file_paths"]]
            self._file_info = list(info.get("files") or [])
            self._topics = {
                t["topic_metadata"]["name"]: (t["topic_metadata"]["type"], int(t["message_count"]))
                for t in info["topics_with_message_count"]
            }
            self.message_count = int(info["message_count"])
            mode = str(info.get("compression_mode") or "").lower()
        except (KeyError, TypeError, ValueError) as err:
            raise BagReadError(f"invalid bag metadata {where!r}: {err!r} missing or malformed") \
                from err
        if version > 9:
            raise BagReadError(
                f"bag metadata {where!r} has rosbag2 version {version}; this reader supports "
                "up to 9: update rosbags"
            )
        if storage_id not in ("mcap", "sqlite3"):
            raise BagReadError(
                f"bag {str(self.path)!r} uses storage {storage_id!r}; supported: mcap, sqlite3"
            )
        if missing := [str(p) for p in self.files if not p.is_file()]:
            raise BagReadError(
                f"bag {str(self.path)!r} lists split files that are missing: {missing}"
            )
        self._compressed = mode not in ("", "none")

    def _init_from_file(self) -> None:
        """A single storage file (``.mcap`` / ``.db3``) read as a one-split bag."""
        self.files = [self.path]
        self._file_info = []
        self._compressed = False
        try:
            with Reader(self.path) as whole:
                self._topics = {
                    name: (info.msgtype, info.msgcount) for name, info in whole.topics.items()
                }
                self.message_count = whole.message_count
        except (ReaderError, OSError) as err:
            raise BagReadError(f"cannot read bag file {str(self.path)!r}: {err}") from err

    @property
    def topics(self) -> dict[str, str]:
        """Topic name -> message type."""
        return {name: t for name, (t, _) in self._topics.items()}

    @property
    def counts(self) -> dict[str, int]:
        """Topic name -> message count (from the bag metadata)."""
        return {name: n for name, (_, n) in self._topics.items()}

    def messages(self, topics=None):
        """Yield ``(topic, msgtype, timestamp_ns, message)`` in timestamp order.

        Parameters
        ----------
        topics : iterable of str, optional
            Only these topics; all when None.

        Yields
        ------
        tuple
            Topic name, message type, record timestamp (ns) and the
            deserialised rosbags message object.

        Raises
        ------
        BagReadError
            A requested topic is not in the bag, or a file cannot be read.
        """
        if topics is not None:
            wanted = set(topics)
            if unknown := sorted(wanted - set(self._topics)):
                raise BagReadError(
                    f"bag {str(self.path)!r} has no topic(s) {unknown}; "
                    f"available: {sorted(self._topics)}"
                )
        else:
            wanted = None
        if self._compressed:
            yield from self._messages_compressed(wanted)
            return
        for cluster in self._clusters():
            streams = [self._file_messages(f, wanted) for f in cluster]
            if len(streams) == 1:
                yield from streams[0]
            else:  # heapq.merge is stable: on equal timestamps earlier files come first
                yield from heapq.merge(*streams, key=lambda item: item[2])

    def timestamps(self, topics):
        """Yield ``(topic, timestamp_ns)`` of every message on ``topics``, file by file,
        without deserialising anything (for counting a long bag quickly)."""
        wanted = set(topics)
        if not wanted:
            return
        paths = [self.path] if self._compressed else self.files
        for path in paths:
            try:
                with Reader(path) as part:
                    conns = [c for c in part.connections if c.topic in wanted]
                    if not conns:
                        continue
                    for conn, timestamp, _data in part.messages(conns):
                        yield conn.topic, timestamp
            except (ReaderError, OSError) as err:
                raise BagReadError(
                    f"cannot read split {str(path)!r} of bag {str(self.path)!r}: {err}"
                ) from err

    def _clusters(self) -> list[list[Path]]:
        """Group consecutive split files whose time ranges overlap.

        Files of one group are merged; groups are read one after the other, so
        at most one group of files is open at a time (a long recording has
        thousands of splits).
        """
        clusters: list[list[Path]] = []
        latest = None  # largest timestamp (ns) seen in earlier files
        for path, first, last in self._ranges():
            # A file starting at the previous maximum does not interleave:
            # reading it after the earlier files keeps write order on ties.
            if clusters and latest is not None and first < latest:
                clusters[-1].append(path)
            else:
                clusters.append([path])
            latest = last if latest is None else max(latest, last)
        return clusters

    def _ranges(self) -> list[tuple[Path, int, int]]:
        """(file, first timestamp, last timestamp) in ns of each non-empty split."""
        known = {}
        for entry in self._file_info:
            try:
                start = int(entry["starting_time"]["nanoseconds_since_epoch"])
                last = start + int(entry["duration"]["nanoseconds"])
                known[PurePath(entry["path"]).name] = (start, last, int(entry["message_count"]))
            except (KeyError, TypeError, ValueError):
                continue
        ranges = []
        for path in self.files:
            if path.name in known:
                first, last, count = known[path.name]
            else:
                try:
                    with Reader(path) as part:
                        first, last = part.start_time, part.end_time - 1
                        count = part.message_count
                except (ReaderError, OSError) as err:
                    raise BagReadError(
                        f"cannot read split {str(path)!r} of bag {str(self.path)!r}: {err}"
                    ) from err
            if count:
                ranges.append((path, first, last))
        return ranges

    def _file_messages(self, path: Path, wanted):
        try:
            with Reader(path) as part:
                conns = [c for c in part.connections if wanted is None or c.topic in wanted]
                if not conns:
                    return
                _register_bag_types(self._typestore, conns)
                for conn, timestamp, data in part.messages(conns):
                    yield conn.topic, conn.msgtype, timestamp, self._deserialize(data, conn, path)
        except (ReaderError, OSError) as err:
            raise BagReadError(
                f"cannot read split {str(path)!r} of bag {str(self.path)!r}: {err}"
            ) from err

    def _messages_compressed(self, wanted):
        # Compressed bags (not written by SplitBagWriter): rosbags decompresses
        # and yields file after file.
        with Reader(self.path) as whole:
            conns = [c for c in whole.connections if wanted is None or c.topic in wanted]
            if not conns:
                return
            _register_bag_types(self._typestore, conns)
            for conn, timestamp, data in whole.messages(conns):
                yield conn.topic, conn.msgtype, timestamp, self._deserialize(data, conn, self.path)

    def _deserialize(self, data, conn, path):
        try:
            return self._typestore.deserialize_cdr(data, conn.msgtype)
        except SerdeError:
            pass  # maybe trailing bytes: retried below
        except Exception as err:  # unknown type etc.
            raise BagReadError(
                f"cannot deserialise a {conn.msgtype} message on {conn.topic!r} in "
                f"{str(path)!r}: {err}"
            ) from err
        try:
            return _deserialize_ignoring_tail(self._typestore, data, conn.msgtype)
        except Exception as err:
            raise BagReadError(
                f"cannot deserialise a {conn.msgtype} message on {conn.topic!r} in "
                f"{str(path)!r}: {err}"
            ) from err

    def close(self) -> None:
        """Release the bag (files are opened per read; kept for symmetry)."""
        self._closed = True

    def __enter__(self) -> "Bag":
        return self

    def __exit__(self, exc_type, exc, tb) -> bool:
        self.close()
        return False


def open_bag(path, *, typestore=None) -> Bag:
    """Open a rosbag2 bag folder (or a single ``.mcap`` / ``.db3`` file).

    Parameters
    ----------
    path : str or os.PathLike
        Bag folder with ``metadata.yaml``.
    typestore : rosbags.typesys.store.Typestore, optional
        Types for deserialisation; ROS 2 Jazzy by default.

    Returns
    -------
    Bag
        Usable as a context manager; see :meth:`Bag.messages`.

    Raises
    ------
    BagReadError
        No bag at ``path``, or it cannot be read. A leftover unfinished split
        is not an error: it is ignored with a warning (see :func:`recover_note`).
    """
    return Bag(path, typestore=typestore)


def read_messages(path, topics=None):
    """Messages of a bag in timestamp order.

    The bag is opened (and checked) by this call; messages are read lazily.

    Parameters
    ----------
    path : str or os.PathLike
        Bag folder.
    topics : iterable of str, optional
        Only these topics; all when None.

    Returns
    -------
    iterator of tuple
        ``(topic, msgtype, timestamp_ns, message)``: topic name, message type,
        record timestamp in ns, deserialised rosbags message.

    Raises
    ------
    BagReadError
        No bag at ``path``, it cannot be read, or a topic is not in it.
    """
    bag = open_bag(path)
    if topics is not None:
        topics = list(topics)
        if unknown := sorted(set(topics) - set(bag.topics)):
            raise BagReadError(
                f"bag {str(bag.path)!r} has no topic(s) {unknown}; available: {sorted(bag.topics)}"
            )
    return bag.messages(topics)


def topic_types(path) -> dict[str, str]:
    """Topic name -> message type of a bag.

    Raises
    ------
    BagReadError
        No bag at ``path``, or it cannot be read.
    """
    with open_bag(path) as bag:
        return bag.topics
