"""duplicates: each message a recorder gets on two subscriptions, recorded once, without ROS."""

import random

import pytest

from arm_control.runtime import duplicates


def deliveries(rng, messages, lag):
    """
    Deliver each message as the two subscriptions of a recorder get it, each side in order.

    A 'latched' publisher's message comes on both sides (0: volatile, 1: transient local), a
    'volatile' one's on side 0 only, a 'history' one (published before the transient-local
    subscription joined) on side 1 only, first, as it matches; then one side runs up to `lag`
    messages ahead of the other (the messages are numbered in the order they were published).
    """
    out = [(1, m) for m in messages if m[0] == 'history']
    sides = ([m for m in messages if m[0] != 'history'],
             [m for m in messages if m[0] == 'latched'])
    at = [0, 0]
    while at[0] < len(sides[0]) or at[1] < len(sides[1]):
        heads = [sides[s][at[s]][1] if at[s] < len(sides[s]) else float('inf') for s in (0, 1)]
        side = rng.choice([s for s in (0, 1) if heads[s] < heads[1 - s] + lag])
        out.append((side, sides[side][at[side]]))
        at[side] += 1
    return out


@pytest.mark.parametrize('seed', range(20))
@pytest.mark.parametrize('with_info', [True, False])
def test_each_message_is_recorded_once_whichever_subscription_brings_it_first(seed, with_info):
    """
    Record each message once, in any interleaving of the two sides up to the depth apart.

    Latched, volatile and history messages mixed; each publisher sends the same bytes several
    times (the reference node's repeats), each a message of its own. Without MessageInfo the
    bytes are all there is: two publishers' messages of the same bytes could be taken for two
    copies of one, so here each publisher's bytes are its own.
    """
    rng, depth = random.Random(seed), 50
    messages = [('history', k, b'R' if k % 2 else f'history {k}'.encode()) for k in range(3)]
    for k in range(3, 600):
        kind = rng.choice(['latched', 'volatile', 'volatile'])
        same = {'latched': b'R', 'volatile': b'U'}[kind]
        messages.append((kind, k, same if rng.random() < 0.3 else f'{kind} {k}'.encode()))
    got = []
    d = duplicates.Duplicates(depth)
    for side, (kind, k, data) in deliveries(rng, messages, depth):
        info = {'source_timestamp': 10**18 + 7 * k, 'publication_sequence_number': k}
        if d.first(side, duplicates.key(data, info if with_info else None)):
            got.append(data if not with_info else (data, k))
    want = [m[2] if not with_info else (m[2], m[1]) for m in messages]
    assert sorted(got) == sorted(want)
    assert max(len(g) for w in d.waiting for g in w) <= 2 * depth      # it stays bounded


def test_the_key_is_the_publication_with_info_and_the_bytes_without():
    """Two messages of the same bytes are two with MessageInfo; without, one (their hash)."""
    a = {'source_timestamp': 5, 'publication_sequence_number': 1}
    b = {'source_timestamp': 6, 'publication_sequence_number': 2}
    assert duplicates.key(b'x', a) == (5, 1) != duplicates.key(b'x', b)
    assert duplicates.key(b'x') == duplicates.key(b'x') != duplicates.key(b'y')
