"""Decoding: lengths and ranges checked, deterministic and hashable specs, gene positions."""

from __future__ import annotations

import dataclasses

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from coroboree.robot.genome import (
    GenotypeError,
    decode_body,
    decode_controller,
    decode_cpg,
    decode_filter,
)
from coroboree.robot.morphology import HEX, QUAD
from tests.conftest import random_genotypes


@pytest.mark.parametrize("layout", [QUAD, HEX])
def test_same_genotype_same_spec_and_hash(layout):
    cb, f = random_genotypes(layout.name, 3)
    a = decode_controller(layout.name, cb, f)
    b = decode_controller(layout.name, list(cb), list(f))
    assert a == b and hash(a) == hash(b)
    cb2 = list(cb)
    cb2[0] = cb2[0] % 10 + 1
    assert decode_controller(layout.name, cb2, f) != a


@pytest.mark.parametrize("layout", [QUAD, HEX])
def test_wrong_length_or_range_is_rejected(layout):
    cb, f = random_genotypes(layout.name, 4)
    with pytest.raises(GenotypeError, match="genes, expected"):
        decode_controller(layout.name, cb[:-1], f)
    with pytest.raises(GenotypeError, match="outside 0..10"):
        decode_controller(layout.name, [11] + cb[1:], f)
    with pytest.raises(GenotypeError, match="outside 0..10"):
        decode_filter(layout.name, [-1] + f[1:])
    with pytest.raises(GenotypeError, match="integer"):
        decode_body(layout.name, [1.5] + [1] * 8)


def test_unknown_morphology():
    with pytest.raises(ValueError, match="unknown morphology"):
        decode_cpg("octopod", [1] * 23)


def _changed_fields(a, b, prefix=""):
    out = set()
    for f in dataclasses.fields(a):
        va, vb = getattr(a, f.name), getattr(b, f.name)
        if dataclasses.is_dataclass(va):
            out |= _changed_fields(va, vb, prefix + f.name + ".")
        elif va != vb:
            out.add(prefix + f.name)
    return out


def test_quadruped_cpg_is_read_front_to_back():
    base = [5] * 23
    first = list(base)
    first[0] = 9  # b = 0.2 p0
    assert _changed_fields(decode_cpg("quad", base), decode_cpg("quad", first)) == {"neuron.b"}
    last = list(base)
    last[22] = 9  # W[2][1] = n2 + n3 p22
    assert _changed_fields(decode_cpg("quad", base), decode_cpg("quad", last)) == {"w"}


def test_hexapod_cpg_is_read_back_to_front():
    base = [5] * 28
    last = list(base)
    last[27] = 9
    assert _changed_fields(decode_cpg("hex", base), decode_cpg("hex", last)) == {"neuron.b"}


def test_filter_output_matrix_is_the_first_genes_row_major():
    base = [5] * QUAD.filter_genes
    g = list(base)
    g[1] = 10  # outw[0][1]
    spec = decode_filter("quad", g)
    assert spec.outw[0][1] == pytest.approx(10.0)
    assert spec.outw[0][0] == pytest.approx(0.0)
    g = list(base)
    g[-1] = 10
    assert decode_filter("quad", g).decay == pytest.approx(0.55)


@settings(max_examples=50, deadline=None)
@given(st.sampled_from([QUAD, HEX]), st.data())
def test_decoded_values_stay_in_their_ranges(layout, data):
    cb = data.draw(
        st.lists(
            st.integers(0, 10), min_size=layout.genotype_length, max_size=layout.genotype_length
        )
    )
    f = data.draw(
        st.lists(st.integers(0, 10), min_size=layout.filter_genes, max_size=layout.filter_genes)
    )
    spec = decode_controller(layout.name, cb, f)
    assert 0 <= spec.cpg.neuron.b <= 0.2 and 0 <= spec.cpg.neuron.a <= 2
    assert all(-2.2 <= v <= -0.2 for row in spec.cpg.adj for v in row if v != 0)
    assert all(-6 / 5 - 1e-12 <= v <= 0 for row in spec.filter.adj for v in row)
    assert all(-10 <= v <= 10 for row in spec.filter.outw for v in row)
    assert 0.05 <= spec.filter.decay <= 0.55
    assert len(spec.filter.outw) == layout.n_limbs == len(spec.cpg.adj)
