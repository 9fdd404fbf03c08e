"""Humen Bridge (Pearl River, 1997): reconstructed and calibrated.

Hua et al. (2007), section 4.3, give: a suspension bridge of 888 m main span
(Zheng and Yang 1998), a streamlined steel box girder (36.1 m wide, 3.0 m
deep in the paper; 35.6 m elsewhere), two main cables 33 m apart, hangers
every 12 m, reinforced-concrete towers 150.5 m high, and the flutter results
of Table 4 and of the text (85.90 m/s / 0.2781 Hz undamped and 92.23 m/s /
0.2752 Hz with 0.5 % damping, Theodorsen derivatives).  No natural
frequency, section value, side span or support condition is published
there.  This module rebuilds the bridge with
:mod:`flutterbench.cases.suspension`, with every value the paper does not
give stated in :data:`ASSUMPTIONS`, and calibrates two deck stiffnesses
inside physical bounds (:data:`PARAMETERS`) to the two natural frequencies
of the section data in ``DATA.md`` (:data:`TARGETS`) with
:func:`flutterbench.structure.calibration.calibrate`.

**Which mode is the 0.1117 Hz one.**  The section data call 0.1117 Hz the
fundamental vertical ("heave") frequency.  For this geometry it cannot be a
*symmetric* vertical mode: with sag d = L/10.5 = 84.6 m the cable's
gravity stiffness (``H = w L^2 / (8 d)`` for a weight ``w`` per length) makes
the string frequencies ``f_n = (n / 2) sqrt(g / (8 d))``, independent of the
mass: 0.060 Hz, 0.120 Hz, ...  The first antisymmetric vertical mode (n = 2,
no cable stretching) is at 0.120 Hz (deck bending and a longitudinal
restraint of the deck only raise it); the first symmetric one stretches the
cable and lies between 0.060 Hz and Irvine's inextensible limit 2.86 x 0.060
= 0.172 Hz, above the antisymmetric one unless the Irvine parameter is below
4 pi^2.  That needs about a fifth of a real cable's axial stiffness: with a
0.30 m^2 steel cable the parameter is about 140 and the model gives
S-V1 = 0.171 Hz; even 0.07 m^2, at 1.7 GPa dead-load stress, gives 0.122 Hz.
With the deck longitudinally floating, the lowest vertical mode is the
antisymmetric one coupled with the deck's longitudinal sway, at
0.111-0.114 Hz over the whole physical range of the deck's bending
stiffness (0.130 Hz with the deck held longitudinally at one tower).  We therefore read 0.1117 Hz as that mode
(label ``A-V``) and report the first symmetric vertical mode beside it.

The calibrated values are stored in :data:`CALIBRATED`.  To regenerate them::

    python3 -m flutterbench.cases.humen --calibrate
"""
from __future__ import annotations

from ..structure.calibration import Parameter, Target
from ._calibrated import Reconstruction
from .case import Case
from .suspension import SuspensionLayout, SuspensionProperties, suspension_bridge

# --- published (Hua et al. 2007, section 4.3; DATA.md) ----------------------
MAIN_SPAN = 888.0                 # m
SAG_RATIO = 1 / 10.5              # Zheng & Yang (1998), via DATA.md
CABLE_SPACING = 33.0              # m
HANGER_SPACING = 12.0             # m
TOWER_HEIGHT = 150.5              # m (paper; "about 148 m above foundations" elsewhere)
DECK_WIDTH = 35.6                 # m (DATA.md; the paper prints 36.1 m)
DECK_MASS = 18.3e3                # kg/m      (DATA.md section data)
DECK_MASS_MOMENT = 2.09e6         # kg m^2/m  (DATA.md section data)
DAMPING_RATIO = 0.005             # Table 4 and the aeroelastic model test
AIR_DENSITY = 1.225               # kg/m^3, not given by the paper

#: Side spans (back-stay cables, no suspended deck): as reported to us, 302 m
#: and 348.5 m; no stored source confirms them or which bank is which.
SIDE_SPANS = (302.0, 348.5)       # m, towards -x and +x

#: Calibration targets: the two frequencies of the DATA.md section data.
#: The 0.1117 Hz "first vertical" mode is the antisymmetric vertical mode
#: coupled with the floating deck's longitudinal sway (see the module
#: docstring for why it cannot be the first symmetric vertical mode).
TARGETS = (Target(0.1117, "A-V"), Target(0.3612, "S-T"))

LAYOUT = SuspensionLayout(
    main_span=MAIN_SPAN, side_spans=SIDE_SPANS, sag=MAIN_SPAN * SAG_RATIO,
    cable_spacing=CABLE_SPACING, hanger_spacing=HANGER_SPACING, tower_height=TOWER_HEIGHT,
    mid_hanger=3.0, deck_width=DECK_WIDTH, anchor_levels=(0.0, 0.0), backstay_elements=1,
    tower_element=10.0, longitudinal_support="none")

ASSUMED = SuspensionProperties(
    deck_mass=DECK_MASS,
    deck_mass_moment=DECK_MASS_MOMENT,
    deck_area=1.3,            # m^2    steel of a 35.6 x 3.0 m orthotropic box
    deck_I_vertical=1.8,      # m^4    calibrated
    deck_I_lateral=150.0,     # m^4    flanges 35.6 m and ~30 m wide
    deck_J=5.0,               # m^4    calibrated; Bredt: 4 A^2 / (ds/t) ~ 5 m^4
    deck_E=2.06e11,           # Pa     steel
    cable_area=0.30,          # m^2    per main cable: dead-load stress ~ 480 MPa
    cable_E=2.0e11,           # Pa     parallel-wire cable
    cable_density=8300.0,     # kg/m^3 of steel: 7850 plus wrapping, bands, paint
    hanger_stress=3.0e8,      # Pa     dead-load stress that sizes every hanger
    hanger_E=1.4e11,          # Pa     wire-rope hangers
    hanger_density=8500.0,    # kg/m^3 of steel area, sockets included
    tower_area=40.0,          # m^2    two hollow RC legs of ~20 m^2
    tower_I_long=300.0,       # m^4    two legs, longitudinal bending
    tower_I_lat=4000.0,       # m^4    portal frame (legs 33 m apart, three cross-beams)
    tower_J=220.0,            # m^4    legs' own torsion plus their differential bending
    tower_E=3.45e10,          # Pa     C50 concrete
    tower_density=2600.0,     # kg/m^3 reinforced concrete
)

#: The calibrated parameters: start values, bounds and where they come from.
PARAMETERS = (
    Parameter("deck_I_vertical", 1.8, 1.0, 3.0, unit="m^4",
              note="vertical bending of a 3.0 m deep, 35.6 m wide orthotropic steel box "
                   "(flanges of 0.9 and 0.55 m^2 effective steel 3 m apart ~ 1.3-2 m^4)"),
    Parameter("deck_J", 5.0, 2.5, 12.0, unit="m^4",
              note="St Venant torsion of the closed box, Bredt 4 A^2 / (ds/t) with "
                   "A ~ 85-95 m^2 enclosed and 12-16 mm plates: 4-7 m^4; wider bounds for "
                   "the fairings and plate stiffeners"),
)

#: Calibrated values, as printed by ``python3 -m flutterbench.cases.humen --calibrate``.
CALIBRATED = {
    "deck_I_vertical": 1.65155,
    "deck_J": 6.78777,
}

#: Settings of the calibration that produced CALIBRATED.
CALIBRATION_OPTIONS = dict(n_modes=20, pairing="ordered", ftol=1e-12, xtol=1e-12, gtol=1e-12,
                           fd_step=1e-3, max_nfev=40, n_starts=1, seed=0)

ASSUMPTIONS = (
    "given by the paper (4.3): suspension bridge, main span 888 m; streamlined steel box "
    "girder 3.0 m deep; two main cables 33 m apart; hangers every 12 m; RC towers 150.5 m "
    "high; nothing else about the structure",
    "from DATA.md (Zheng & Yang 1998 and a public research repository without a stated "
    "source): sag/span 1/10.5; deck width B = 35.6 m (the paper prints 36.1 m); section "
    "mass 18 300 kg/m and mass moment 2.09e6 kg m^2/m; fundamental frequencies 0.1117 Hz "
    "(vertical) and 0.3612 Hz (torsional). A public page confirms 'single-span, two-hinged, "
    "simply supported suspension bridge, sag ratio 1/10.5, flat closed streamlined steel "
    "box 35.6 m wide' (dunkablog.com, 2010) and portal towers of two hollow RC legs with "
    "three cross-beams (readke.com)",
    "section mass and mass moment read as the girder's own (with surfacing and fittings): "
    "radius of gyration 10.7 m, about B/sqrt(12) = 10.3 m for a wide box; the main cables "
    "and hangers carry their own mass on top. Read as equivalent values that include the "
    "cables, the girder alone would have a 7.2 m radius of gyration, too small for a "
    "35.6 m flat box, and S-T1 would stay above 0.39 Hz even at J = 2.5 m^4 (the cables' "
    "gravity stiffness is too stiff for that little inertia)",
    "side spans 302 m (x < 0) and 348.5 m (x > 888 m): back-stay cables only, no suspended "
    "deck; lengths as reported to us, not confirmed by a stored source; which bank is "
    "which is not known; anchorages (cable intersection points) at deck level, fixed",
    "assumed elevations: cable 3.0 m above the deck spine at mid-span, so that the saddles "
    "are 87.6 m and the tower base 62.9 m below/above the deck (navigation clearance "
    "60 m is reported)",
    "model: fishbone deck (one spine of 3D beams at the section's centroid, rigid arms out "
    "to the hanger anchorages at y = +-16.5 m), one node per hanger station (74 deck "
    "elements); main cables one truss per 12 m panel; vertical hangers; back-stays one "
    "straight truss each with Ernst's modulus (their local modes are left out: with 8 "
    "elements per back-stay they fall at 0.32-0.39 Hz and mix with the S-T mode)",
    "assumed towers: one equivalent column per tower on the bridge axis, fixed at the base, "
    "saddles on rigid arms at the top; C50 concrete E = 3.45e10 Pa, nu = 0.2, area 40 m^2 "
    "at 2600 kg/m^3; I 300 m^4 longitudinal, 4000 m^4 lateral, J 220 m^4",
    "assumed deck: steel E = 2.06e11 Pa, nu = 0.3, area 1.3 m^2, lateral I 150 m^4",
    "assumed cables: 0.30 m^2 of steel per main cable, E = 2.0e11 Pa, 8300 kg/m^3 of steel "
    "area; hangers sized at 300 MPa dead-load stress, E = 1.4e11 Pa, 8500 kg/m^3",
    "assumed deck supports: a single simply supported span, held vertically, laterally "
    "and in torsion at both towers (bearings on the cross-beams, taken as rigid); "
    "longitudinally floating (free at both towers, buffers and dampers not modelled)",
    "dead load: the geometry is the equilibrium (funicular) shape under the lumped weight "
    "of deck, hangers and cables (sag 84.57 m at mid-span), with the main-span horizontal "
    "force in the back-stays; hangers carry the deck's weight at their station (no "
    "dead-load bending or axial force in the deck), towers in compression; all axial "
    "forces enter as geometric stiffness (Wagner torsion term neglected)",
    "the 0.1117 Hz fundamental vertical frequency is taken as the first antisymmetric "
    "vertical mode (coupled with the floating deck's longitudinal sway): a first symmetric "
    "vertical mode at 0.1117 Hz is not possible with a 1/10.5 sag and a steel cable (see "
    "flutterbench.cases.humen); the model's first S-V mode is at about 0.17 Hz",
    "aerodynamic forces on the deck only (cables, hangers and towers carry none); air "
    "density 1.225 kg/m^3",
    "mode labels: from the deck spine's kinetic energy; a mode with less than half of its "
    "kinetic energy in the deck is labelled by the element group that carries most of the "
    "rest ('cable': main-cable local modes)",
    "calibrated within physical bounds (flutterbench.cases.humen.PARAMETERS): deck vertical "
    "I {deck_I_vertical:.3g} m^4, torsion constant {deck_J:.3g} m^4; least squares on "
    "log-frequency errors, modes paired by label in order".format(**CALIBRATED),
)

DESCRIPTION = ("Hua et al. (2007) 4.3: Humen suspension bridge, 888 m main span, "
               "reconstructed fishbone model calibrated to its fundamental frequencies")


_RECONSTRUCTION = Reconstruction(
    name="humen", generator=suspension_bridge, layout=LAYOUT, assumed=ASSUMED,
    calibrated=CALIBRATED, parameters=PARAMETERS, targets=TARGETS, options=CALIBRATION_OPTIONS,
    description=DESCRIPTION, assumptions=ASSUMPTIONS)


#: ``humen_properties(values=None)``: the assumed properties updated with
#: ``values`` (default: CALIBRATED), a :class:`SuspensionProperties`.
humen_properties = _RECONSTRUCTION.properties

#: ``humen_model(values=None, layout=LAYOUT)``: the bridge in its dead-load
#: state for parameter ``values`` (default: the calibrated ones; missing
#: names keep their assumed values), a
#: :class:`~flutterbench.cases.suspension.SuspensionModel`.
humen_model = _RECONSTRUCTION.model


STAND_IN = ("flutter derivatives: Theodorsen closed form. For the paper's first analysis "
            "(85.90 m/s, 92.23 m/s) that is the paper's own choice; for Table 4 (measured "
            "A2*, A3*, H1* at 0 and +3 deg, shown only as Fig. 21) it is a STAND-IN: no "
            "published tabulated set of a comparable box girder was found")


def humen(values=None, damping_ratio=None) -> Case:
    """Built-in case ``humen``: the calibrated reconstruction, Theodorsen derivatives.

    ``damping_ratio`` (default None: undamped, as the paper's first analysis);
    Table 4 uses 0.005 (:data:`DAMPING_RATIO`).
    """
    return _RECONSTRUCTION.case(values, air_density=AIR_DENSITY, stand_in=STAND_IN,
                                damping_ratio=damping_ratio)


#: Re-run the calibration that produced :data:`CALIBRATED` (see
#: :meth:`~flutterbench.cases._calibrated.Reconstruction.recalibrate`).
recalibrate = _RECONSTRUCTION.recalibrate

#: The targets against the model at ``values`` (default: CALIBRATED), see
#: :meth:`~flutterbench.cases._calibrated.Reconstruction.compare`.
compare = _RECONSTRUCTION.compare


def _main(argv=None):
    return _RECONSTRUCTION.main("python3 -m flutterbench.cases.humen",
                                "Humen Bridge: compare with the target frequencies or "
                                "regenerate the calibration", argv)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(_main())
