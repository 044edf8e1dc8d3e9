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
    Foam::viscosityModels::DruckerPragerCap

Description
    Apparent (Bingham-type) viscosity of a cohesive, compressible bulk solid
    whose yield stress follows an extended Drucker-Prager model with an
    elliptic compressive cap (equation numbers of the foam-bulk seed paper,
    "Building a numerical model for bulk materials from standard shear test
    data").

    Equivalent shear stress (eq 2):
    \f[
        q = q_0 + \sqrt{3}\,\eta\,\dot\gamma
    \f]
    so that, with \f$\dot\gamma\f$ = strainRate() = sqrt(2)|symm(grad U)|,
    the kinematic apparent viscosity is
    \f[
        \nu = \min\left(\nu_{max},
              \frac{1}{\rho_B}\left[\frac{q_0}
              {\sqrt{3}\max(\dot\gamma, \dot\gamma_{min})} + \eta\right]\right)
    \f]

    Static part q0 (all stresses in Pa; p in Pa = rhoB*p for kinematic p):
    - cone (eq 3), active for p <= p_e:
      \f[ q_0 = d + p \tan\varphi_\beta, \quad d = d_0 + m_d p_e \f] (eq 6)
    - cap (eq 4), active for p > p_e:
      \f[ q_0 = \frac{1}{R}\sqrt{R^2 (d + p_e\tan\varphi_\beta)^2
                 - (p - p_e)^2} \f]
      with \f$ R = R_0 + \Gamma_R \ln(p_e/p_0) \f$ (eq 7); q0 = 0 beyond the
      end of the ellipse, p > p_e + R (d + p_e tan phi_beta).
    - q0 is never negative: in tension (p < 0) the cone leaves the cohesion
      or less, down to 0.

    The pressure at steady-state flow p_e is known in one of three ways
    (keyword state):
    - critical: the material flows at steady state, p_e = max(p, pMin);
      the cap is then never active.
    - density: p_e is fixed by the bulk density through eq 5 inverted,
      \f$ p_e = p_0 \exp((\rho_B - \rho_{B0})/(\rho_s \Gamma)) \f$.
    - history: p_e is the largest p a material parcel has seen; it is
      carried with the flow (upwind transport with phi, implicit Euler in
      time: in a transient run with the run's time step, in a steady run
      with a local pseudo time step, each cell's transit time V/outflow, so
      that it moves on by about a cell per iteration) and
      p_e = max(p_e, p, pMin) after each transport step. Material entering
      through an inflow patch (inletOutlet) brings max(p, pMin) of the cells
      it enters.
      It is the registered field "pe", written and read on restart.

    Under-relaxation between iterations (not in the paper): nu becomes
    nu + f (nu_new - nu) with f = nuRelax. With nuRelaxMin < nuRelax the
    factor becomes each cell's own (adaptive) once the iteration stalls: when
    the relative update sum|nu_new - nu|/sum(nu) has not fallen below 0.9 of
    its lowest for nuRelaxStall corrections (logged). Then a cell whose update
    reverses its sign from one correct() to the next (an oscillation) halves
    f, down to nuRelaxMin, and one whose update keeps its sign grows f by 1.2,
    up to nuRelax; the count of cells below nuRelax is logged at write times.
    A run that converges never stalls and keeps the one factor.

    Whether p is kinematic (simpleFoam, pimpleFoam) or in Pa (interFoam) is
    detected from the dimensions of the pressure field.

    Optionally (lengthScale l > 0, not in the paper) the strain rate in nu is
    a nonlocal one: the local strain rate smoothed over the length l by a
    Helmholtz equation with zero-gradient walls,
    \f[ \dot\gamma_l - l^2 \nabla^2 \dot\gamma_l = \dot\gamma \f]
    (solved to 1e-10 with PCG, or with the fvSolution entry gammaDotSmooth if
    there is one), and eq 2 takes the larger of the two,
    \f$ \max(\dot\gamma, \dot\gamma_l) \f$. So the flow fluidizes the
    material within about l of it (nu falls there, as the cooperative creep
    of nonlocal granular fluidity), while the stress nowhere exceeds the
    yield stress q0/sqrt(3) + eta gammaDot; l = 0 is eq 2 as written.

Usage
    In constant/transportProperties:
    \table
        Property    | Description                          | Required | Default
        rhoB        | bulk density [kg/m3]                 | yes      |
        tanPhiBeta  | cone slope tan(phi_beta) [-], eq 3   | yes      |
        d0          | cohesion at p_e = 0 [Pa], eq 6       | yes      |
        md          | cohesion hardening [-], eq 6         | no       | 0
        state       | critical, density or history         | no       | critical
        rhoB0       | bulk density at p0 [kg/m3], eq 5     | density  |
        rhoS        | particle density [kg/m3], eq 5       | density  |
        Gamma       | compressibility [-], eq 5            | density  |
        p0          | reference pressure [Pa], eqs 5, 7    | no       | 1000
        cap         | use the cap (eq 4)                   | no       | yes
        R0          | cap shape at p0 [-], eq 7            | cap      |
        GammaR      | cap shape slope [-], eq 7            | no       | 0
        eta         | plastic viscosity [Pa s], eq 2       | no       | 0
        nuMax       | viscosity limit [m2/s]               | yes      |
        gammaDotMin | strain-rate floor [1/s]              | no       | 1e-6
        pMin        | smallest p_e [Pa]                    | no       | 0
        nuRelax     | under-relaxation of nu, (0, 1]       | no       | 1
        nuRelaxMin  | adaptive: least factor, (0, nuRelax] | no       | nuRelax
        nuRelaxStall | stalled corrections before it starts | no      | 200
        lengthScale | strain-rate smoothing length [m]     | no       | 0
        writeFields | write q0, pe and yielded             | no       | no
        pName       | name of the pressure field           | no       | p
    \endtable

    Example:
    \verbatim
    transportModel  DruckerPragerCap;

    DruckerPragerCapCoeffs
    {
        rhoB        500;
        tanPhiBeta  0.83;
        d0          300;
        md          0.1;
        state       critical;
        cap         no;
        eta         10;
        nuMax       100;
        gammaDotMin 1e-6;
        nuRelax     0.5;
        nuRelaxMin  0.02;
        writeFields yes;
    }
    \endverbatim

    and in system/controlDict: libs ("libDruckerPragerCapViscosity.so");

SourceFiles
    DruckerPragerCap.C

\*---------------------------------------------------------------------------*/

#ifndef DruckerPragerCap_H
#define DruckerPragerCap_H

#include "viscosityModel.H"
#include "dimensionedScalar.H"
#include "volFields.H"
#include "Enum.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace viscosityModels
{

/*---------------------------------------------------------------------------*\
                      Class DruckerPragerCap Declaration
\*---------------------------------------------------------------------------*/

class DruckerPragerCap
:
    public viscosityModel
{
public:

    //- How the pressure at steady-state flow p_e is known
    enum class stateType { critical, density, history };

    //- Names of the states
    static const Enum<stateType> stateTypeNames;


private:

    // Private data

        //- The coefficients sub-dictionary
        dictionary coeffs_;

        //- Bulk density [kg/m3]
        scalar rhoB_;

        //- Cone slope tan(phi_beta) [-] (eq 3)
        scalar tanPhiBeta_;

        //- Cohesion at p_e = 0 [Pa] (eq 6)
        scalar d0_;

        //- Cohesion hardening slope [-] (eq 6)
        scalar md_;

        //- How p_e is known
        stateType state_;

        //- Bulk density at p0 [kg/m3] (eq 5)
        scalar rhoB0_;

        //- Particle density [kg/m3] (eq 5)
        scalar rhoS_;

        //- Compressibility [-] (eq 5)
        scalar Gamma_;

        //- Reference pressure [Pa] (eqs 5, 7)
        scalar p0_;

        //- Use the compressive cap (eq 4)
        bool cap_;

        //- Cap shape at p0 [-] (eq 7)
        scalar R0_;

        //- Cap shape slope [-] (eq 7)
        scalar GammaR_;

        //- Plastic viscosity [Pa s] (eq 2)
        scalar eta_;

        //- Viscosity limit [m2/s]
        scalar nuMax_;

        //- Strain-rate floor [1/s]
        scalar gammaDotMin_;

        //- Smallest p_e [Pa]
        scalar pMin_;

        //- Under-relaxation factor of nu between iterations (0, 1]
        scalar nuRelax_;

        //- Smallest per-cell factor of the adaptive relaxation, (0, nuRelax];
        //  nuRelax: the one factor nuRelax everywhere
        scalar nuRelaxMin_;

        //- Corrections without a new low of the nu update before the adaptive
        //  relaxation starts (0: from the first)
        label nuRelaxStall_;

        //- The adaptive relaxation is on
        bool adaptive_;

        //- Lowest relative nu update so far, sum|nuNew - nu|/sum(nu)
        scalar bestUpdate_;

        //- Corrections since the last new low of the update
        label sinceBest_;

        //- Per-cell relaxation factor (adaptive relaxation)
        scalarField cellRelax_;

        //- Per-cell nu update of the previous correct() (adaptive relaxation)
        scalarField lastUpdate_;

        //- Length over which the strain rate is smoothed [m]; 0: local
        scalar lengthScale_;

        //- Write q0, pe and yielded
        bool writeFields_;

        //- Name of the pressure field
        word pName_;

        //- Kinematic viscosity
        volScalarField nu_;

        //- Pressure at steady-state flow [Pa] (history state, or writeFields)
        autoPtr<volScalarField> pe_;

        //- Static equivalent shear stress [Pa] (writeFields)
        autoPtr<volScalarField> q0_;

        //- 1 where the material yields (nu below nuMax), else 0 (writeFields)
        autoPtr<volScalarField> yielded_;


    // Private Member Functions

        //- Read and check the coefficients; FatalIOError on a bad value
        void readCoeffs();

        //- Pressure in Pa, or zero if the pressure field does not exist yet
        tmp<volScalarField> pressurePa() const;

        //- p_e for the states critical and density [Pa]
        tmp<volScalarField> peField(const volScalarField& pPa) const;

        //- Carry p_e with the flow and raise it to p (history state)
        void updateHistory(const volScalarField& pPa);

        //- q0 from the cone (eqs 3, 6) and the cap (eqs 4, 7) [Pa]
        tmp<volScalarField> calcQ0
        (
            const volScalarField& pPa,
            const volScalarField& pe
        ) const;

        //- The strain rate of eq 2 [1/s]: local, or the larger of it and its
        //  smoothing over lengthScale
        tmp<volScalarField> gammaDot() const;

        //- The unrelaxed viscosity; updates the written fields
        tmp<volScalarField> calcNu();

        //- Allocate the optional fields
        void makeFields();

        //- nu towards nuNew with each cell's own factor (nuRelaxMin < nuRelax)
        void relaxAdaptive(const volScalarField& nuNew);


public:

    //- Runtime type information
    TypeName("DruckerPragerCap");


    // Constructors

        //- Construct from components
        DruckerPragerCap
        (
            const word& name,
            const dictionary& viscosityProperties,
            const volVectorField& U,
            const surfaceScalarField& phi
        );


    //- Destructor
    virtual ~DruckerPragerCap() = default;


    // Member Functions

        //- Return the laminar viscosity
        virtual tmp<volScalarField> nu() const
        {
            return nu_;
        }

        //- Return the laminar viscosity for patch
        virtual tmp<scalarField> nu(const label patchi) const
        {
            return nu_.boundaryField()[patchi];
        }

        //- Correct the laminar viscosity (with under-relaxation nuRelax,
        //  per cell down to nuRelaxMin)
        virtual void correct();

        //- Read transportProperties dictionary
        virtual bool read(const dictionary& viscosityProperties);
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace viscosityModels
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
