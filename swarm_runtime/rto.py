"""Retransmission timer of the lockstep protocol, scaled to the observed round trip.

The world re-sends the clock and a silent robot's frame, the coordinator re-sends a
silent robot's unconfirmed tasks, when the answer is later than the usual round trip.
The timer is TCP's (RFC 6298): a smoothed round-trip time ``srtt`` and its mean deviation
``rttvar`` from samples of answers to messages that were *not* re-sent (Karn's rule, so
that a late answer to a re-send never shrinks the estimate — except for an answer that
came sooner after the re-send than any round trip, which must answer the first send:
without that, round trips stretched by a stall on a TCP link would never be sampled and
every stall would trigger a spurious re-send), and a timeout
``srtt + 4 rttvar`` clamped to ``[lo, hi]``. Re-sends are idempotent (agents answer a
repeated frame with their cached command, tasks carry sequence numbers), so an early
re-send only costs traffic; a late one costs wall time, never correctness — which is what
keeps a lossy lockstep run identical to a fault-free one with the same seed (DESIGN §3).
"""

from __future__ import annotations

__all__ = ["RetransmitTimer"]


class RetransmitTimer:
    """Round-trip estimate and retransmission timeout (RFC 6298 §2, Karn's rule).

    Parameters
    ----------
    lo, hi : float
        Bounds of the timeout, seconds (``hi`` is usually a fraction of the lockstep
        timeout, so that several re-sends fit in before a tick is given up).
    initial : float
        Timeout before the first sample.

    Examples
    --------
    >>> t = RetransmitTimer(lo=0.05, hi=2.0, initial=1.0)
    >>> t.rto
    1.0
    >>> for _ in range(50):
    ...     t.sample(0.2)
    >>> round(t.srtt, 3), 0.2 <= t.rto < 0.25
    (0.2, True)
    >>> t.sample(10.0); t.rto   # one outlier is clamped, not trusted blindly
    2.0
    """

    ALPHA = 0.125
    BETA = 0.25

    def __init__(self, lo: float = 0.05, hi: float = 2.0, initial: float = 1.0) -> None:
        if not 0 < lo <= hi:
            raise ValueError(f"RetransmitTimer: need 0 < lo <= hi, got lo={lo}, hi={hi}")
        self.lo, self.hi = lo, hi
        self.srtt: float | None = None
        self.rttvar = 0.0
        self._initial = min(hi, max(lo, initial))
        self.samples = 0
        self.min_rtt = float("inf")

    def sample(self, rtt: float) -> None:
        """Feed one round trip (seconds) of an answer to a message sent once."""
        if rtt < 0:
            return
        self.samples += 1
        self.min_rtt = min(self.min_rtt, rtt)
        if self.srtt is None:
            self.srtt, self.rttvar = rtt, rtt / 2
            return
        self.rttvar = (1 - self.BETA) * self.rttvar + self.BETA * abs(self.srtt - rtt)
        self.srtt = (1 - self.ALPHA) * self.srtt + self.ALPHA * rtt

    @property
    def rto(self) -> float:
        """Seconds to wait for an answer before re-sending."""
        if self.srtt is None:
            return self._initial
        return min(self.hi, max(self.lo, self.srtt + 4.0 * self.rttvar))

    def answers_original(self, since_resend: float) -> bool:
        """True when an answer ``since_resend`` seconds after a re-send must be the answer to
        the first send (it came sooner than any round trip seen: the re-send was spurious),
        so that its round trip is a valid sample (Eifel detection, RFC 3522, by timing).

        >>> t = RetransmitTimer(); t.sample(0.2)
        >>> t.answers_original(0.05), t.answers_original(0.19)
        (True, False)
        """
        return since_resend < 0.75 * self.min_rtt

    def snapshot(self) -> dict[str, float]:
        """srtt, rttvar and rto in milliseconds, for ``result.json``."""
        return {"srtt_ms": round(1000 * (self.srtt or 0.0), 2), "rttvar_ms": round(1000 * self.rttvar, 2),
                "rto_ms": round(1000 * self.rto, 2), "samples": self.samples}
