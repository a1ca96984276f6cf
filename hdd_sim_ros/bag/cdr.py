"""Exact CDR bytes of a message for the bag: what stock readers accept.

``rclpy.serialization.serialize_message`` (Fast DDS type support, ROS 2 Jazzy) returns a
buffer as long as Fast DDS's *estimate* of the serialized size, not the size it actually
wrote. The estimate aligns the elements of every sequence of 8-byte values to 8 even when
the sequence is empty, so a ``sensor_msgs/JointState`` with an empty ``effort`` comes out 4
bytes too long per empty sequence (one more empty sequence, 8 bytes). The extra bytes are
uninitialised memory. ROS 2 ignores them; stock ``rosbags`` (``AnyReader.deserialize``)
accepts at most 3 trailing bytes and raises "CDR message size mismatch".

:func:`exact_cdr` cuts the buffer to the size the CDR rules give (rosbags' generated
``getsize_cdr`` for the type, which only reads field lengths and so works on rclpy message
objects as well as on rosbags ones). The bytes kept are the ones Fast DDS wrote; nothing is
re-encoded.
"""
import logging

LOG = logging.getLogger(__name__)

ENCAPSULATION_BYTES = 4
"""CDR encapsulation header (representation id and options) in front of the payload."""


class CdrSizer:
    """Cuts serialized messages to their exact CDR size, one cached size function per type.

    Parameters
    ----------
    typestore : rosbags.typesys.store.Typestore
        Definitions of the recorded types (ROS 2 Jazzy for the standard interfaces).
    """

    def __init__(self, typestore):
        self.typestore = typestore
        self._getsize = {}

    def size(self, msg, msgtype):
        """CDR size of ``msg`` in bytes, encapsulation header included.

        ``msg`` is any object with the type's field names (an rclpy or rosbags message).
        """
        getsize = self._getsize.get(msgtype)
        if getsize is None:
            getsize = self._getsize[msgtype] = self.typestore.get_msgdef(msgtype).getsize_cdr
        return ENCAPSULATION_BYTES + getsize(0, msg, self.typestore)

    def exact(self, data, msg, msgtype):
        """``data`` (the CDR of ``msg``) without the bytes past the end of the message.

        A buffer shorter than the computed size is returned unchanged (and logged): that
        would mean the size rules and the serializer disagree, and cutting could lose data.
        """
        size = self.size(msg, msgtype)
        if len(data) == size:
            return data
        if len(data) < size:
            LOG.warning("%s: serialized %d bytes, CDR size %d: kept as serialized", msgtype, len(data), size)
            return data
        return bytes(memoryview(data)[:size])
