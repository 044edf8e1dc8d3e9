/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | foam-bulk: bulk solids in OpenFOAM
   \\    /   O peration     |
    \\  /    A nd           | Built against OpenFOAM v1912 (openfoam.com)
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    GNU General Public License v3 or later, as OpenFOAM.

Class
    Foam::bulkElastoPlasticLaw

Description
    The constitutive law of a bulk solid at rest (the filling state) for
    bulkStressFoam: small-strain hypoelasticity whose stiffness follows the
    compaction law, limited by the Drucker-Prager cone. Equation numbers are
    the foam-bulk seed paper's ("Building a numerical model for bulk
    materials from standard shear test data").

    Stresses: the solver's sigma is the Cauchy stress with tension positive
    (the solid-mechanics convention); p = -tr(sigma)/3 is compressive
    positive, q = sqrt(3 J2) = sqrt(3/2)|dev(sigma)|.

    Poisson's ratio from the lambda-meter (eq 9): a laterally confined,
    frictionless elastic column has sigma_h/sigma_v = nu/(1 - nu), so
    \f[ \nu = \lambda/(1 + \lambda) \f]

    Tangent stiffness from the compaction law (eq 10,
    rho_b = rho_bLambda + rho_s Gamma ln(p_lambda/p0)): in confined
    compaction d eps_v = d rho_b/rho_b and p_lambda is proportional to
    sigma_v, so the constrained modulus is
    \f[
        M = \frac{\rho_b \sigma_v}{\rho_s \Gamma}
          = \frac{3 \rho_b p}{(1 + 2\lambda) \rho_s \Gamma}
    \f]
    and Young's modulus E = M (1 + nu)(1 - 2 nu)/(1 - nu)
    = 3 rho_b p (1 - lambda)/((1 + lambda) rho_s Gamma) (the bulk modulus is
    rho_b p/(rho_s Gamma), eq 10 applied to p). rho_b is the unit weight
    rhoB. Where p -> 0 (the free surface) eq 10 gives no stiffness; p is
    floored at pMin there. With stiffness uniform, E is the given one.

    Yield (eq 3) with the cohesion of eq 6:
    \f[ q_0 = d + p \tan\varphi_\beta, \quad d = d_0 + m_d p_e \f]
    At rest the bed is compacted: its density is eq 10's at p_lambda = p,
    and eq 5 gives the p_e of that density,
    \f[ p_e = p \exp((\rho_{b\lambda} - \rho_{b0})/(\rho_s \Gamma)) \f]
    (p_e < p when rho_bLambda < rho_b0: compaction packs looser than
    steady flow, the bed is normally consolidated; p_e = 0 for p < 0).
    A trial stress with q > q0 is returned radially in the deviatoric plane
    at fixed p (plastic flow without dilatancy), one with q0 < 0 (tension
    beyond the apex p = -d0/tan(phi_beta)) to the apex.

Usage
    In constant/bulkStressProperties:
    \table
        Property    | Description                            | Required | Default
        rhoB        | bulk density, unit weight [kg/m3]      | yes      |
        lambda      | lateral stress ratio, eq 9 [-]         | yes      |
        stiffness   | compaction (eq 10) or uniform          | no       | compaction
        rhoS        | particle density [kg/m3], eq 10        | compaction |
        Gamma       | compressibility [-], eqs 5, 10         | compaction, cone |
        pMin        | floor of p in the stiffness [Pa]       | no       | 0.01 p0
        E           | Young's modulus [Pa]                   | uniform  |
        plasticity  | return to the cone (eq 3)              | no       | yes
        tanPhiBeta  | cone slope tan(phi_beta) [-], eq 3     | cone     |
        d0          | cohesion at p_e = 0 [Pa], eq 6         | cone     |
        md          | cohesion hardening [-], eq 6           | no       | 0
        rhoBLambda  | compaction density at p0 [kg/m3], eq 10 | md > 0  |
        rhoB0       | steady-flow density at p0 [kg/m3], eq 5 | md > 0  |
        p0          | reference pressure [Pa], eqs 5, 10     | no       | 1000
    \endtable
    (compaction: needed with stiffness compaction; cone: with plasticity;
    rhoBLambda, rhoB0 and rhoS (and Gamma) give p_e and are needed when
    md > 0.)

    Example:
    \verbatim
    rhoB        480;
    lambda      0.4992;
    stiffness   compaction;
    rhoS        1400;
    Gamma       0.01432;
    pMin        10;
    plasticity  yes;
    tanPhiBeta  0.8305;
    d0          348;
    md          0.1922;
    rhoBLambda  476.8;
    rhoB0       479.8;
    p0          1000;
    \endverbatim

SourceFiles
    bulkElastoPlasticLaw.C

\*---------------------------------------------------------------------------*/

#ifndef bulkElastoPlasticLaw_H
#define bulkElastoPlasticLaw_H

#include "dictionary.H"
#include "volFields.H"
#include "Enum.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                    Class bulkElastoPlasticLaw Declaration
\*---------------------------------------------------------------------------*/

class bulkElastoPlasticLaw
{
public:

    //- Where the stiffness comes from
    enum class stiffnessType { compaction, uniform };

    //- Names of the stiffness types
    static const Enum<stiffnessType> stiffnessTypeNames;


private:

    // Private data

        //- Bulk density, the unit weight [kg/m3]
        scalar rhoB_;

        //- Lateral stress ratio of the lambda-meter (eq 9) [-]
        scalar lambda_;

        //- Where the stiffness comes from
        stiffnessType stiffness_;

        //- Particle density [kg/m3] (eq 10)
        scalar rhoS_;

        //- Compressibility [-] (eqs 5, 10)
        scalar Gamma_;

        //- Reference pressure [Pa] (eqs 5, 10)
        scalar p0_;

        //- Floor of p in the compaction stiffness [Pa]
        scalar pMin_;

        //- Young's modulus of the uniform stiffness [Pa]
        scalar E_;

        //- Return to the cone
        bool plastic_;

        //- Cone slope tan(phi_beta) [-] (eq 3)
        scalar tanPhiBeta_;

        //- Cohesion at p_e = 0 [Pa] (eq 6)
        scalar d0_;

        //- Cohesion hardening [-] (eq 6)
        scalar md_;

        //- Compaction density at p0 [kg/m3] (eq 10)
        scalar rhoBLambda_;

        //- Steady-flow density at p0 [kg/m3] (eq 5)
        scalar rhoB0_;

        //- p_e/p at rest, exp((rhoBLambda - rhoB0)/(rhoS Gamma)) [-]
        scalar peRatio_;


public:

    // Constructors

        //- Construct from the dictionary (constant/bulkStressProperties)
        explicit bulkElastoPlasticLaw(const dictionary& dict);


    // Member Functions

        //- Read and check the coefficients; FatalIOError on a bad value
        bool read(const dictionary& dict);

        //- Bulk density, the unit weight [kg/m3]
        scalar rhoB() const
        {
            return rhoB_;
        }

        //- Poisson's ratio from lambda [-]
        scalar nu() const
        {
            return lambda_/(1 + lambda_);
        }

        //- Return to the cone is on
        bool plastic() const
        {
            return plastic_;
        }

        //- p_e/p at rest [-]
        scalar peRatio() const
        {
            return peRatio_;
        }

        //- Return one trial stress to the cone; true if it yielded
        bool returnToCone(symmTensor& sigma) const;

        //- Young's modulus at the pressures p [Pa]
        tmp<scalarField> E(const scalarField& p) const;

        //- Young's modulus at the stress sigma, internal and boundary [Pa]
        void correctE(volScalarField& E, const volSymmTensorField& sigma)
            const;

        //- Summary of the coefficients and what follows from them
        void report(Ostream& os) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
