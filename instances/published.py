"""Facts about the published dataset that its random stream does not hold.

Source: the paper's dataset repository, https://github.com/Sghambari/3D-dataset-for-mathematical-modelling
(the eight files TestCase1_1..TestCase1_4 and TestCase2_1..TestCase2_4; the 150x150 to 250x250
files were never published). Read off those files: ``Start``, ``Goal`` and ``StartAltitude`` as
stored (1-based ``[row col]``), and the ``rho`` row, identical in all eight files. Eq. 2
(``instances.constants.air_density_ratio``) reproduces ``rho`` to one unit in the last place
but not to the bit (four of 41 levels differ: MATLAB's ``power`` rounds differently), so the
row is kept here exactly, as hexadecimal doubles. Everything else in a file follows from the
generator's replay of the dataset's stream (``instances.generator``, ``source="dataset"``).
"""

from __future__ import annotations

from dataclasses import dataclass

SOURCE = "https://github.com/Sghambari/3D-dataset-for-mathematical-modelling"


@dataclass(frozen=True)
class PublishedFile:
    size: int  # n: the grid is n x n
    version: int  # 1..4
    start: tuple[int, int]  # 1-based [row col], as the file's Start
    goal: tuple[int, int]  # 1-based [row col], as the file's Goal
    start_altitude: int  # 1-based level, as the file's StartAltitude


PUBLISHED = {
    "TestCase1_1": PublishedFile(size=50, version=1, start=(8, 48), goal=(45, 7), start_altitude=1),
    "TestCase1_2": PublishedFile(size=50, version=2, start=(7, 9), goal=(49, 42), start_altitude=1),
    "TestCase1_3": PublishedFile(size=50, version=3, start=(48, 41), goal=(13, 11), start_altitude=1),
    "TestCase1_4": PublishedFile(size=50, version=4, start=(46, 7), goal=(9, 38), start_altitude=1),
    "TestCase2_1": PublishedFile(size=100, version=1, start=(6, 97), goal=(92, 9), start_altitude=1),
    "TestCase2_2": PublishedFile(size=100, version=2, start=(11, 17), goal=(87, 93), start_altitude=1),
    "TestCase2_3": PublishedFile(size=100, version=3, start=(86, 90), goal=(4, 4), start_altitude=1),
    "TestCase2_4": PublishedFile(size=100, version=4, start=(95, 11), goal=(3, 92), start_altitude=1),
}

# The files' rho row (levels 1..41), as float.hex() of each double.
PUBLISHED_RHO_HEX = (
    "0x1.ffc11140025b9p-1",
    "0x1.ff82286b58a3dp-1",
    "0x1.ff434581a00eep-1",
    "0x1.ff04688275d74p-1",
    "0x1.fec5916d773a6p-1",
    "0x1.fe86c04241795p-1",
    "0x1.fe47f50071d8bp-1",
    "0x1.fe092fa7a5a15p-1",
    "0x1.fdca70377a1efp-1",
    "0x1.fd8bb6af8ca11p-1",
    "0x1.fd4d030f7a7a8p-1",
    "0x1.fd0e5556e102ap-1",
    "0x1.fccfad855d935p-1",
    "0x1.fc910b9a8d8a9p-1",
    "0x1.fc526f960e49ap-1",
    "0x1.fc13d9777d35fp-1",
    "0x1.fbd5493e77b80p-1",
    "0x1.fb96beea9b3c0p-1",
    "0x1.fb583a7b8531cp-1",
    "0x1.fb19bbf0d30c7p-1",
    "0x1.fadb434a22439p-1",
    "0x1.fa9cd08710517p-1",
    "0x1.fa5e63a73ab44p-1",
    "0x1.fa1ffcaa3eed7p-1",
    "0x1.f9e19b8fba82ep-1",
    "0x1.f9a340574afd4p-1",
    "0x1.f964eb008de91p-1",
    "0x1.f9269b8b20d63p-1",
    "0x1.f8e851f6a158cp-1",
    "0x1.f8aa0e42ad07cp-1",
    "0x1.f86bd06ee17e2p-1",
    "0x1.f82d987adc59fp-1",
    "0x1.f7ef66663b3dep-1",
    "0x1.f7b13a309bcf2p-1",
    "0x1.f77313d99bb70p-1",
    "0x1.f734f360d8a1fp-1",
    "0x1.f6f6d8c5f040dp-1",
    "0x1.f6b8c40880476p-1",
    "0x1.f67ab528266d2p-1",
    "0x1.f63cac24806d3p-1",
    "0x1.f5fea8fd2c05fp-1",
)
