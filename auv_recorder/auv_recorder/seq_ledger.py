"""Which published samples a reader never got, from the writers' sequence numbers.

Every DDS sample carries its writer's publication sequence number (1, 2, 3, ... per
writer; rclpy's ``take_message`` returns it in the message info). A recorder that notes
the numbers it took can say, when it closes, how many samples its writer published that
are not in the bag: the gaps inside the span it saw, and (for a reader that was matched
before the writer's first sample, as in the SIL graph) the ones before the first it saw.
Samples published after the last one it took cannot be seen this way.

Plain Python, no rclpy: ``tests/unit/test_seq_ledger.py`` checks it on synthetic sequences.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ['TopicLedger', 'SequenceLedger']


@dataclass
class TopicLedger:
    """One topic's sequence numbers as taken."""

    first: int
    last: int
    count: int
    single_writer: bool = True  # False once a number did not increase: more than one writer
    first_gap: int | None = None  # the first number missing inside the span

    @property
    def missing_in_span(self) -> int | None:
        """Samples between the first and the last taken that never arrived (None: several writers)."""
        return self.last - self.first + 1 - self.count if self.single_writer else None

    @property
    def missing_before(self) -> int | None:
        """Samples the writer published before the first one taken (None: several writers)."""
        return self.first - 1 if self.single_writer else None


class SequenceLedger:
    """Per topic: the first, last and number of publication sequence numbers taken."""

    def __init__(self) -> None:
        self.topics: dict[str, TopicLedger] = {}

    def add(self, topic: str, seq: int | None) -> None:
        """Note that sample number ``seq`` of ``topic`` was taken (None: rmw gave no number)."""
        if seq is None:
            return
        e = self.topics.get(topic)
        if e is None:
            self.topics[topic] = TopicLedger(seq, seq, 1)
            return
        e.count += 1
        if seq > e.last:
            if seq > e.last + 1 and e.first_gap is None and e.single_writer:
                e.first_gap = e.last + 1
            e.last = seq
        else:
            e.single_writer = False  # a second writer's numbers, or a writer that restarted

    def missing(self, *, count_before_first: bool) -> dict[str, int]:
        """Topic -> samples known to be missing (topics with several writers are left out)."""
        out: dict[str, int] = {}
        for topic, e in self.topics.items():
            if not e.single_writer:
                continue
            # both are ints for a single writer (None only for several)
            n = (e.missing_in_span or 0) + ((e.missing_before or 0) if count_before_first else 0)
            if n:
                out[topic] = n
        return out

    def describe(self, topic: str, *, count_before_first: bool) -> str:
        """One line on what of ``topic`` is missing."""
        e = self.topics[topic]
        parts = []
        if e.missing_in_span:
            parts.append(
                f'{e.missing_in_span} between samples #{e.first} and #{e.last} of its writer '
                f'(the first one missing: #{e.first_gap})'
            )
        if count_before_first and e.missing_before:
            parts.append(f'{e.missing_before} before the first one taken (#{e.first})')
        return f'{topic}: published samples not in the bag: ' + '; '.join(parts)
