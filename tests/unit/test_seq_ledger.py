"""The recorder's count of published samples that are not in the bag (auv_recorder.seq_ledger)."""
from __future__ import annotations

from auv_recorder.seq_ledger import SequenceLedger


def _ledger(topic_seqs: dict[str, list[int | None]]) -> SequenceLedger:
    ledger = SequenceLedger()
    for topic, seqs in topic_seqs.items():
        for s in seqs:
            ledger.add(topic, s)
    return ledger


def test_a_whole_stream_misses_nothing():
    ledger = _ledger({'/clock': list(range(1, 1001)), '/auv/imu': [1, 2, 3]})
    assert ledger.missing(count_before_first=True) == {}
    assert ledger.topics['/clock'].count == 1000 and ledger.topics['/clock'].first_gap is None


def test_gaps_inside_the_span_are_counted_and_the_first_one_named():
    seqs = list(range(1, 65)) + list(range(70, 101)) + list(range(103, 201))
    ledger = _ledger({'/clock': seqs})
    assert ledger.missing(count_before_first=False) == {'/clock': 5 + 2}
    e = ledger.topics['/clock']
    assert (e.first, e.last, e.count, e.first_gap) == (1, 200, 193, 65)
    assert '7 between samples #1 and #200' in ledger.describe('/clock', count_before_first=False)
    assert 'the first one missing: #65' in ledger.describe('/clock', count_before_first=False)


def test_a_late_start_counts_only_when_asked():
    ledger = _ledger({'/auv/imu': list(range(11, 51))})
    assert ledger.missing(count_before_first=False) == {}
    assert ledger.missing(count_before_first=True) == {'/auv/imu': 10}
    assert '10 before the first one taken (#11)' in ledger.describe('/auv/imu', count_before_first=True)


def test_a_second_writer_makes_the_topic_unknowable_not_wrong():
    ledger = _ledger({'/auv/imu': [1, 2, 3, 1, 4, 2], '/clock': [1, 3]})
    assert ledger.topics['/auv/imu'].single_writer is False
    assert ledger.topics['/auv/imu'].missing_in_span is None
    assert ledger.missing(count_before_first=True) == {'/clock': 1}


def test_no_sequence_number_means_no_claim():
    ledger = _ledger({'/clock': [None, None]})
    assert ledger.topics == {} and ledger.missing(count_before_first=True) == {}
