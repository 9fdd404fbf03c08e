"""Dongting Lake Bridge (Yueyang, 2000): reconstructed and calibrated to Table 3.

Hua et al. (2007), section 4.2, give the geometry only: three towers, spans
130 + 310 + 310 + 130 m, central tower 123.48 m and side towers 98.3 m above
the pylon base, prestressed-concrete pi-shaped deck 23.4 m wide, two inclined
cable planes with 112 cables each, deck anchorages 8 m apart; and the first
ten natural frequencies and mode shapes of their 925-element ANSYS model
(Table 3).  The deck's mass, inertia and stiffness, the towers' sections and
the cables are not published.  This module rebuilds the bridge with the
generic generator :mod:`flutterbench.cases.cable_stayed`, with every value
that the paper does not give stated in :data:`ASSUMPTIONS`, and calibrates
eight section and support values inside physically reasonable bounds
(:data:`PARAMETERS`) to Table 3 with
:func:`flutterbench.structure.calibration.calibrate`.

The calibrated values are stored in :data:`CALIBRATED`.  To regenerate them::

    python3 -m flutterbench.cases.dongting --calibrate

which runs :func:`recalibrate` (deterministic: fixed start at the
parameters' ``initial`` values, stated tolerances) and prints the constants
to paste here, with the fit report.
"""
from __future__ import annotations

from ..structure.calibration import Parameter, Target
from ._calibrated import Reconstruction
from .case import Case
from .cable_stayed import CableStayedLayout, CableStayedProperties, Fan, Tower, cable_stayed_bridge

# --- published (Hua et al. 2007, section 4.2 and Table 3) ------------------
SPANS = (130.0, 310.0, 310.0, 130.0)      # m
CENTRAL_TOWER_HEIGHT = 123.48             # m above pylon base
SIDE_TOWER_HEIGHT = 98.3                  # m above pylon base
DECK_WIDTH = 23.4                         # m
CABLES_PER_PLANE = 112
CABLE_SPACING = 8.0                       # m along the deck

#: Table 3: the first ten modes (frequency in Hz, label).  "A-LS" is the
#: deck's longitudinal sway, antisymmetric under the mirror about the central
#: tower because ux changes sign.
TABLE3 = (
    Target(0.1369, "A-LS"), Target(0.2332, "A-V"), Target(0.4329, "S-V"),
    Target(0.4884, "A-V"), Target(0.5283, "A-L"), Target(0.6118, "S-L"),
    Target(0.6813, "S-V"), Target(0.8258, "A-V"), Target(0.8574, "S-V"),
    Target(0.9339, "S-T"),
)

# --- reconstructed layout (assumed; see ASSUMPTIONS) -----------------------
_FIRST = 7.0                                # m, tower axis to first anchorage
_SIDE_SPACING = (SPANS[0] - _FIRST) / 17    # m, 18 side-span cables to the end pier
_MAIN = Fan(18, _FIRST, CABLE_SPACING)                    # side tower -> main span
_CENTRAL = Fan(20, _FIRST, CABLE_SPACING)                 # central tower, each side
_BACK = Fan(18, _FIRST, _SIDE_SPACING, anchor=1)          # side tower -> side span

LAYOUT = CableStayedLayout(
    spans=SPANS,
    towers=(Tower(SIDE_TOWER_HEIGHT, _BACK, _MAIN, anchor_top=3.0, anchor_spacing=2.0),
            Tower(CENTRAL_TOWER_HEIGHT, _CENTRAL, _CENTRAL, anchor_top=3.0, anchor_spacing=2.0),
            Tower(SIDE_TOWER_HEIGHT, _MAIN, _BACK, anchor_top=3.0, anchor_spacing=2.0)),
    deck_width=DECK_WIDTH, anchor_y=10.8, deck_level=22.0,
    bearing_drop=2.0, bearing_length=1.0, bearing_y=8.0, max_element=8.0,
)
assert LAYOUT.n_cables == CABLES_PER_PLANE

# --- assumed properties (start values of the calibration) ------------------
E_C50 = 3.45e10  # Pa, C50 concrete (JTG D62-2004, Table 3.1.5)

ASSUMED = CableStayedProperties(
    deck_mass=40.0e3,         # kg/m   calibrated
    deck_gyration=8.0,        # m      calibrated
    deck_area=14.0,           # m^2    pi section: slab 23.4 x 0.3 + two edge girders ~ 3.5 m^2
    deck_I_vertical=8.0,      # m^4    calibrated
    deck_I_lateral=1200.0,    # m^4    calibrated
    deck_J=8.0,               # m^4    calibrated
    deck_E=E_C50,
    tower_E=E_C50,
    tower_area=30.0,          # m^2    two hollow legs of about 15 m^2
    tower_I_long=200.0,       # m^4    calibrated
    tower_I_lat=3000.0,       # m^4    two legs ~ 11 m apart acting as a frame
    tower_J=400.0,            # m^4
    tower_density=2600.0,     # kg/m^3 reinforced concrete
    cable_E=1.95e11,          # Pa     parallel-wire / strand stay cables
    cable_stress=5.5e8,       # Pa     calibrated
    cable_density=9200.0,     # kg/m^3 of steel area: 7850 plus ~17 % HDPE sheath
    bearing_vertical=5.0e9,   # N/m    pot bearing at the tower cross-beam
    bearing_lateral=1.0e8,    # N/m    calibrated
    bearing_longitudinal=0.0,  # floating deck
)

#: The calibrated parameters: start values, bounds and where they come from.
PARAMETERS = (
    Parameter("deck_mass", 40.0e3, 30.0e3, 60.0e3, unit="kg/m",
              note="concrete pi deck 23.4 m wide: 12-16 m^2 x 2600 kg/m^3 plus 5-8 t/m "
                   "surfacing, barriers, cross-beams and anchorage blocks"),
    Parameter("deck_gyration", 8.0, 6.5, 10.0, unit="m",
              note="radius of gyration of the deck mass about the spine: B/sqrt(12) = 6.75 m "
                   "for a uniform plate, up to ~10 m with the mass in the edge girders "
                   "(B/2 = 11.7 m is the limit)"),
    Parameter("deck_I_vertical", 8.0, 4.0, 16.0, unit="m^4",
              note="vertical bending of a 2.5 m deep pi section with two edge girders"),
    Parameter("deck_I_lateral", 1200.0, 600.0, 2500.0, unit="m^4",
              note="lateral bending: slab 0.3 x 23.4^3/12 ~ 320 m^4 plus edge girders "
                   "(2 x 3.5 m^2 x 10.7^2 ~ 800 m^4), up to a fully effective flange"),
    Parameter("deck_J", 8.0, 2.0, 40.0, unit="m^4",
              note="St Venant torsion of the open pi section (~5-10 m^4), raised by "
                   "the warping restraint that the paper's triple-girder model carries"),
    Parameter("tower_I_long", 200.0, 60.0, 400.0, unit="m^4",
              note="longitudinal bending of the two hollow concrete legs "
                   "(2 x 30-150 m^4), one equivalent column"),
    Parameter("cable_stress", 5.5e8, 4.0e8, 6.5e8, unit="Pa",
              note="dead-load stress that sizes every cable (area = tension / stress): "
                   "0.24-0.39 of 1670 MPa, usual for concrete cable-stayed bridges"),
    Parameter("bearing_lateral", 1.0e8, 2.0e7, 5.0e9, unit="N/m",
              note="lateral restraint of the deck at each tower (per side): elastomeric "
                   "wind bearings and the cross-beam's flexibility"),
)

#: Calibrated values, as printed by ``python3 -m flutterbench.cases.dongting --calibrate``
#: (CALIBRATION_OPTIONS; about a minute, ~120 model evaluations; xtol termination).
#: Result: all ten Table 3 modes are the model's modes 1-10 with the paper's labels in
#: the paper's order, RMS error 0.94 %, largest 2.14 % (mode 7, S-V).  deck_I_vertical
#: ends at its upper bound (16 m^4): the remaining misfit of modes 7 and 8 is of model
#: form (fishbone instead of triple girder, assumed cable layout and deck level);
#: letting it reach 24 m^4 gives 21 m^4 and only lowers the RMS error to 0.78 %.
CALIBRATED = {
    "deck_mass": 47834.4,
    "deck_gyration": 7.87413,
    "deck_I_vertical": 16,
    "deck_I_lateral": 1177.22,
    "deck_J": 9.08827,
    "tower_I_long": 128.904,
    "cable_stress": 4.73709e+08,
    "bearing_lateral": 1.73562e+08,
}

#: Settings of the calibration that produced CALIBRATED.
CALIBRATION_OPTIONS = dict(n_modes=15, pairing="ordered", ftol=1e-10, xtol=1e-10, gtol=1e-10,
                           fd_step=1e-3, max_nfev=60, n_starts=1, seed=0)

ASSUMPTIONS = (
    "given by the paper (4.2, Table 3): spans 130+310+310+130 m; towers 98.3, 123.48, "
    "98.3 m above pylon base; prestressed-concrete pi deck 23.4 m wide; two inclined "
    "cable planes, 112 cables per plane, deck anchorages 8 m apart; the frequencies and "
    "shapes of the first ten modes. Nothing else about the structure is published",
    "model: fishbone deck (one spine of 3D beams, rigid arms out to the anchorages at "
    "y = +-10.8 m, the edge-girder axes) instead of the paper's 925-element triple girder "
    "with warping; warping enters only through an effective torsion constant",
    "assumed cable layout: 112 = 2 x 20 (central tower) + 2 x (18 + 18) (side towers); "
    "main spans on a uniform 8 m grid starting 7 m from each tower (8 m closure gap); the "
    "18 back-stays of each side span 123/17 = 7.24 m apart so that the outermost one "
    "anchors over the end pier (18 cables at 8 m do not fit in a 130 m side span)",
    "assumed tower anchorages: on the tower axis (so the cable planes are inclined), "
    "highest 3 m below the top, 2 m apart vertically, longest cable highest",
    "assumed deck level: 22 m above the pylon base at every tower (not published)",
    "assumed towers: one equivalent column per tower on the bridge axis, fixed at the "
    "pylon base (no soil-structure interaction); C50 concrete E = 3.45e10 Pa "
    "(JTG D62-2004), nu = 0.2; area 30 m^2 at 2600 kg/m^3 (two hollow legs); lateral "
    "I = 3000 m^4 and J = 400 m^4 (legs acting as a frame)",
    "assumed deck: C50 concrete E = 3.45e10 Pa, nu = 0.2, area 14 m^2 (pi section)",
    "assumed cables: E = 1.95e11 Pa with Ernst's sag correction at the dead-load stress; "
    "9200 kg/m^3 of steel area (steel plus HDPE sheath); every area = dead-load tension / "
    "design stress; one truss per cable (no cable local modes)",
    "assumed supports: semi-floating deck - vertical pot bearings on the tower cross-beams "
    "(5e9 N/m each, y = +-8 m), lateral bearings at the deck edges, no longitudinal "
    "restraint (mode 1 is a 0.14 Hz longitudinal sway); end piers hold the deck "
    "vertically, laterally and in torsion, free longitudinally",
    "dead load: cable prestresses by the zero-displacement method (no vertical deck "
    "deflection at any anchorage, no settlement at the tower bearings); the outermost "
    "back-stay of each side tower is tensioned so that the tower top does not sway; "
    "cable tensions and deck/tower compression enter as geometric stiffness (Wagner "
    "torsion term neglected); two cable-sizing iterations",
    "mode labels: from the deck spine's kinetic energy (masses on the rigid arms "
    "included); a mode with less than half of its kinetic energy in the deck is labelled "
    "by the element group that carries most of the rest (e.g. 'tower')",
    "calibrated to Table 3 within physical bounds (flutterbench.cases.dongting.PARAMETERS): "
    "deck mass {deck_mass:.4g} kg/m, radius of gyration {deck_gyration:.3g} m, vertical I "
    "{deck_I_vertical:.3g} m^4, lateral I {deck_I_lateral:.4g} m^4, torsion constant "
    "{deck_J:.3g} m^4, tower longitudinal I {tower_I_long:.4g} m^4, cable dead-load "
    "stress {cable_stress:.3g} Pa, lateral bearing {bearing_lateral:.3g} N/m; least "
    "squares on log-frequency errors, modes paired by label in order".format(**CALIBRATED),
)

DESCRIPTION = ("Hua et al. (2007) 4.2: Dongting Lake three-tower cable-stayed bridge, "
               "130+310+310+130 m, reconstructed fishbone model calibrated to Table 3")


_RECONSTRUCTION = Reconstruction(
    name="dongting", generator=cable_stayed_bridge, layout=LAYOUT, assumed=ASSUMED,
    calibrated=CALIBRATED, parameters=PARAMETERS, targets=TABLE3, options=CALIBRATION_OPTIONS,
    description=DESCRIPTION, assumptions=ASSUMPTIONS)


#: ``dongting_properties(values=None)``: the assumed properties updated with
#: ``values`` (default: CALIBRATED), a :class:`CableStayedProperties`.
dongting_properties = _RECONSTRUCTION.properties

#: ``dongting_model(values=None, layout=LAYOUT)``: the bridge in its dead-load
#: state for parameter ``values`` (default: the calibrated ones; missing
#: names keep their assumed values), a
#: :class:`~flutterbench.cases.cable_stayed.CableStayedModel`.
dongting_model = _RECONSTRUCTION.model


STAND_IN = ("flutter derivatives: Theodorsen closed form as a STAND-IN; the paper's measured "
            "derivatives (Fig. 15) are shown only as figures")


def dongting(values=None) -> Case:
    """Built-in case ``dongting``: the calibrated reconstruction.

    The aerodynamic side uses the Theodorsen derivatives as a stand-in: the
    measured derivatives of the paper's Fig. 15 are not tabulated.
    """
    return _RECONSTRUCTION.case(values, air_density=1.225, stand_in=STAND_IN)


#: Re-run the calibration that produced :data:`CALIBRATED` (see
#: :meth:`~flutterbench.cases._calibrated.Reconstruction.recalibrate`).
recalibrate = _RECONSTRUCTION.recalibrate

#: The targets against the model at ``values`` (default: CALIBRATED), see
#: :meth:`~flutterbench.cases._calibrated.Reconstruction.compare`.
compare = _RECONSTRUCTION.compare


def _main(argv=None):
    return _RECONSTRUCTION.main("python3 -m flutterbench.cases.dongting",
                                "Dongting Lake Bridge: compare with Table 3 or regenerate "
                                "the calibrated constants", argv)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(_main())
