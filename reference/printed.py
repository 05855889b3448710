"""The paper's printed figures for image No. 357, as the seed prints them (a leaf: no imports).

Conventions
-----------
* Every figure is text exactly as printed (decimal commas, the seed's DMS style); readers
  parse it through eo_reference.numbers / eo_reference.angles, never by hand.
* Table and formula numbers are the paper's (SOURCES.md, [P]).
* This module imports nothing, so the derivations (which generate code the oracle imports)
  can read the printed figures even when ``reference/_generated/`` does not exist yet.
"""

TABLE_1 = (
    ("100", ("-19,550", "-23,724", "5,862")),
    ("104", ("-13,637", "-24,870", "4,369")),
    ("105", ("-10,701", "-25,447", "4,347")),
    ("201", ("-4,827", "-26,576", "7,349")),
    ("205", ("-20,200", "-23,587", "2,257")),
)
TABLE_1_S = ("-0,0027", "-0,0381", "0,0739")
TABLE_2 = (("A", "0,1906342"), ("B", "0,9816610"), ("C", "0,0005888"), ("D", "27,00991"))
ROUGHNESS_CLAIM = "0,005"  # "discrepancies not exceeding 5 mm", metres
TABLE_3 = ("0,060772", "0,015872", "0,054600")
TABLE_4 = ("-5,14452", "-26,51549", "0,05806")
TABLE_4_CHECK = "3,02254e-7"  # printed 3,02254·10⁻⁷
TABLE_5 = (("d_alpha", "0°21'38\",2"), ("d_omega", "0°07'38\",6"), ("d_kappa", "0°13'59\",7"))
TABLE_6 = (("gamma", "241°20'44\",7"), ("theta", "73°13'49\",6"))
TABLE_7 = (
    ("dY", "-26,47739"), ("dX", "-5,141788"), ("rhumb", "79°00'36.748\""), ("quarter", "III"),
    ("gamma_Y", "259°00'36.748\""), ("X_S", "-0,002732"), ("Y_S", "-0,038100"), ("Z_S", "0,073941"),
    ("gamma_YV", "342°20'07,961\""), ("alpha", "342°41'46\",16"), ("nu", "16°46'10\",4"),
    ("omega", "16°38'31\",8"), ("kappa", "0°13'59\",7"),
)
ZENITH_PLACE = "90°"  # not printed; see the module docstring

T2 = dict(TABLE_2)
T5 = dict(TABLE_5)
T6 = dict(TABLE_6)
T7 = dict(TABLE_7)
