"""Wire contract of the swarm emulator: messages, codec, key expressions. No zenoh here."""

from .codec import DecodeError, decode, decode_any, encode
from .keys import Keys
from .messages import *  # noqa: F401,F403
from .messages import __all__ as _msg_all

__all__ = ["DecodeError", "decode", "decode_any", "encode", "Keys", *_msg_all]
