"""SenderAwareReader: take messages from a topic together with the GID of their publisher.

A live lab stream must come from one publisher; to reject a second one's samples, each
sample has to name who sent it. rcl's ``rmw_message_info_t.publisher_gid`` does, but the
rclpy of ROS 2 Jazzy does not pass it on (``MessageInfo`` has no ``publisher_gid``:
ros2/rclpy#1465, added in rolling by ros2/rclpy#1466), and its ``EventsExecutor`` cannot
call a callback with message info at all. So this reader keeps an rcl subscription of its
own (created through rclpy, never given to the executor) and takes from it with
``rcl_take_serialized_message`` (ctypes), which fills in the message info; the message is
then deserialized with rclpy.

The reader does not wake anyone: its owner calls :meth:`SenderAwareReader.take_all` when
something may have arrived (``RosBus`` subscribes the topic normally as the wake-up, and
polls on a timer for what arrived after it).
"""
import ctypes

from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.serialization import deserialize_message

RCL_RET_OK = 0
RCL_RET_SUBSCRIPTION_TAKE_FAILED = 401
"""rcl's "nothing to take" (rcl/types.h)."""

GID_SIZE = 16
"""RMW_GID_STORAGE_SIZE of Jazzy (rmw/types.h)."""


class _Allocator(ctypes.Structure):
    """rcutils_allocator_t."""

    _fields_ = [("allocate", ctypes.c_void_p), ("deallocate", ctypes.c_void_p),
                ("reallocate", ctypes.c_void_p), ("zero_allocate", ctypes.c_void_p),
                ("state", ctypes.c_void_p)]


class _Uint8Array(ctypes.Structure):
    """rcutils_uint8_array_t (= rcl_serialized_message_t)."""

    _fields_ = [("buffer", ctypes.POINTER(ctypes.c_uint8)), ("buffer_length", ctypes.c_size_t),
                ("buffer_capacity", ctypes.c_size_t), ("allocator", _Allocator)]


class _Gid(ctypes.Structure):
    """rmw_gid_t."""

    _fields_ = [("implementation_identifier", ctypes.c_char_p), ("data", ctypes.c_uint8 * GID_SIZE)]


class _MessageInfo(ctypes.Structure):
    """rmw_message_info_t."""

    _fields_ = [("source_timestamp", ctypes.c_int64), ("received_timestamp", ctypes.c_int64),
                ("publication_sequence_number", ctypes.c_uint64),
                ("reception_sequence_number", ctypes.c_uint64),
                ("publisher_gid", _Gid), ("from_intra_process", ctypes.c_bool)]


def gid_text(data):
    """A GID (bytes or a sequence of ints) as dotted hex, as ``ros2 topic info -v`` prints it.

    >>> gid_text(bytes(range(16)))
    '00.01.02.03.04.05.06.07.08.09.0a.0b.0c.0d.0e.0f'
    """
    return ".".join(f"{b:02x}" for b in bytes(data))


def _libraries():
    # the libraries rclpy has loaded already (dlopen finds them by their soname)
    rcl = ctypes.CDLL("librcl.so")
    rcutils = ctypes.CDLL("librcutils.so")
    rcl.rcl_take_serialized_message.argtypes = [ctypes.c_void_p, ctypes.POINTER(_Uint8Array),
                                                ctypes.POINTER(_MessageInfo), ctypes.c_void_p]
    rcl.rcl_take_serialized_message.restype = ctypes.c_int
    rcutils.rcutils_get_default_allocator.restype = _Allocator
    rcutils.rcutils_uint8_array_init.argtypes = [ctypes.POINTER(_Uint8Array), ctypes.c_size_t,
                                                 ctypes.POINTER(_Allocator)]
    rcutils.rcutils_uint8_array_fini.argtypes = [ctypes.POINTER(_Uint8Array)]
    return rcl, rcutils


class SenderAwareReader:
    """An rcl subscription of ``node`` on ``topic``; :meth:`take_all` yields (message, GID text).

    Raises RuntimeError when rcl cannot be reached (the error says so; the run stops before
    any live sample is used)."""

    def __init__(self, node, msg_type, topic, qos):
        try:
            self._rcl, self._rcutils = _libraries()
        except (OSError, AttributeError) as exc:
            raise RuntimeError(f"{topic}: cannot read the publisher of each sample (rcl not reachable "
                               f"through ctypes: {exc})") from None
        self._msg_type = msg_type
        msg_type.__class__.__import_type_support__()
        with node.handle:
            self._sub = _rclpy.Subscription(node.handle, msg_type, topic, qos.get_c_qos_profile())
        self._buffer = _Uint8Array()
        allocator = self._rcutils.rcutils_get_default_allocator()
        if self._rcutils.rcutils_uint8_array_init(ctypes.byref(self._buffer), 1024, ctypes.byref(allocator)):
            raise RuntimeError(f"{topic}: cannot allocate the serialized message buffer")
        self._info = _MessageInfo()

    def take_all(self):
        """Every message waiting, oldest first, as ``(message, publisher GID text)``."""
        out = []
        while True:
            ret = self._rcl.rcl_take_serialized_message(self._sub.pointer, ctypes.byref(self._buffer),
                                                        ctypes.byref(self._info), None)
            if ret == RCL_RET_SUBSCRIPTION_TAKE_FAILED:
                return out
            if ret != RCL_RET_OK:
                raise RuntimeError(f"rcl_take_serialized_message failed with rcl error {ret}")
            data = ctypes.string_at(self._buffer.buffer, self._buffer.buffer_length)
            out.append((deserialize_message(data, self._msg_type), gid_text(self._info.publisher_gid.data)))

    def close(self):
        """Release the subscription and the buffer (before the node is destroyed)."""
        if self._sub is not None:
            self._sub.destroy_when_not_in_use()
            self._sub = None
            self._rcutils.rcutils_uint8_array_fini(ctypes.byref(self._buffer))
