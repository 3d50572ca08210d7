"""Physical constants (CODATA 2018, SI) and the paper's material defaults (Table I).

Every value is SI unless the name carries its unit.
"""

E_CHARGE = 1.602176634e-19  # C
K_B = 1.380649e-23  # J/K
N_A = 6.02214076e23  # 1/mol
EPS0 = 8.8541878128e-12  # F/m
FARADAY = E_CHARGE * N_A  # C/mol
R_GAS = K_B * N_A  # J/(mol K)

# Water ion product at 25 C, (mol/l)^2 -> (mol/m^3)^2: Kw = 1e-14 M^2 = 1e-8 (mol/m^3)^2
KW_MOL2_PER_L2 = 1.0e-14
KW_MOL2_PER_M6 = KW_MOL2_PER_L2 * 1.0e6

# Diffusion coefficients in water at 25 C, m^2/s
D_H = 9.31e-9
D_OH = 5.27e-9
D_MG = 0.706e-9
D_CL = 2.03e-9

# Paper Table I and shared/physics.md defaults
ZRO2_RADIUS = 420e-9  # m (840 nm diameter)
ZRO2_DENSITY = 5890.0  # kg/m^3
ZRO2_HAMAKER = 7.23e-20  # J (attractive; the table's sign is a typo)
ZRO2_YOUNG = 205e9  # Pa
ZRO2_POISSON = 0.23
WATER_VISCOSITY = 1.0e-3  # Pa s
WATER_EPS_R = 78.0
TEMPERATURE = 298.0  # K
H_MIN_DEFAULT = 0.4e-9  # m, minimum surface separation for the vdW singularity
