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
    - history: p_e is the largest p a material parcel has seen, carried
      with the flow and raised to max(p, pMin) after each transport step
      (peHistory). It is the registered field "pe", written and read on
      restart.

    Under-relaxation between iterations (not in the paper, nuRelaxation): nu
    becomes nu + f (nu_new - nu) with f = nuRelax. With nuRelaxMin < nuRelax
    the factor becomes each cell's own (adaptive) once the iteration stalls,
    nuRelaxStall corrections without a new low of the relative update; each
    cell's factor then halves, down to nuRelaxMin, where the update reverses
    its sign and grows by 1.2, up to nuRelax, where it keeps it. Its state is
    written (nuRelaxFactor, nuRelaxUpdate, uniform/nuRelaxation) and read on
    restart, as is nu itself, so that a continued run goes on as an
    uninterrupted one.

    The coefficients of a part of the model are read and checked only where
    that part is used: rhoB0, rhoS and Gamma in the density state, R0 and
    GammaR where the cap is on (cap yes and state density or history).

    Whether p is kinematic (simpleFoam, pimpleFoam) or in Pa (interFoam) is
    detected from the dimensions of the pressure field.

    Rheology (keyword rheology, not in the paper):
    - druckerPrager (default): the cone's slope is tan(phi_beta), rate
      independent, as above.
    - muI: the slope grows with the inertial number
      \f$ I = \dot\gamma d_p/\sqrt{p/\rho_s} \f$ as the mu(I) law of
      Jop, Forterre & Pouliquen (Nature 441, 2006) from the material's own
      \f$ \mu_s = \tan\varphi_\beta/\sqrt{3} \f$,
      \f[ q_0 = d + \sqrt{3}\,\mu(I)\, p, \quad
           \mu(I) = \mu_s + \frac{\Delta\mu}{I_0/I + 1} \f]
      (the cap's top, d + sqrt(3) mu(I) p_e, likewise), optionally with the
      partial regularisation of Barker & Gray (J. Fluid Mech. 828, 2017)
      below the inertial number where mu(I) becomes ill posed: see
      muIFriction. The strain rate of I is that of eq 2, with its floor.

    As the powder phase of interFoam (phases (powder air) in
    transportProperties, these coefficients in the powder's sub-dictionary)
    the yield stress takes the effective pressure, p less the air's
    hydrostatic pressure, and only the powder's volume fraction of the cell
    (in full above alphaYield): see powderPhase. rhoB is then the phase's rho.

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
        Property     | Description                             | Required | Default
        rhoB         | bulk density [kg/m3], > 0    | yes (a mixture: no) | a mixture: the phase's rho
        tanPhiBeta   | cone slope tan(phi_beta) [-], >= 0, eq 3 | yes     |
        d0           | cohesion at p_e = 0 [Pa], >= 0, eq 6    | yes      |
        md           | cohesion hardening [-], >= 0, eq 6      | no       | 0
        state        | critical, density or history            | no       | critical
        rhoB0        | bulk density at p0 [kg/m3], > 0, eq 5   | density  |
        rhoS         | particle density [kg/m3], > 0, eq 5     | density, muI |
        Gamma        | compressibility [-], > 0, eq 5          | density  |
        p0           | reference pressure [Pa], > 0, eqs 5, 7  | no       | 1000
        cap          | use the cap (eq 4)                      | no       | yes
        R0           | cap shape at p0 [-], > 0, eq 7          | cap on   |
        GammaR       | cap shape slope [-], eq 7               | no       | 0
        eta          | plastic viscosity [Pa s], >= 0, eq 2    | no       | 0
        nuMax        | viscosity limit [m2/s], > 0             | yes      |
        gammaDotMin  | strain-rate floor [1/s], > 0            | no       | 1e-6
        pMin         | smallest p_e [Pa], >= 0                 | no       | 0
        nuRelax      | under-relaxation of nu, (0, 1]          | no       | 1
        nuRelaxMin   | least adaptive factor, (0, nuRelax]     | no       | nuRelax
        nuRelaxStall | stalled corrections before the adaptive relaxation starts, an integer >= 0 | no | 200
        lengthScale  | strain-rate smoothing length [m], >= 0  | no       | 0
        writeFields  | write q0, pe, yielded; pEff (a mixture); inertialNumber, muI (muI) | no | no
        pName        | name of the pressure field              | no       | p
        rheology     | druckerPrager or muI                    | no       | druckerPrager
        particleSize | particle size d_p [m], > 0              | muI      |
        muDelta      | mu(I) increase Delta mu [-], >= 0       | no       | 0.28
        I0           | mu(I) scale I_0 [-], > 0                | no       | 0.4
        regularisation | none or BarkerGray (muI)              | no       | none
        alphaReg     | Barker & Gray's alpha, (0, alpha_1]     | no       | alpha_1
        alphaName    | the powder's volume fraction, or none   | no       | alpha.PHASE in a mixture, else none
        alphaYield   | full yield stress from this alpha up, [0, 1] | no  | 0.1
        rhoAmbient   | the air's density [kg/m3], >= 0         | no       | the other phase's rho in a mixture, else 0
        pAmbient     | the air's pressure at hRef [Pa]         | no       | 0
    \endtable
    density: required in the state density, else ignored; cap on: required
    where cap is yes and the state is density or history, else ignored (as
    GammaR); muI: required in the rheology muI, where muDelta, I0 and
    regularisation are read (alphaReg with BarkerGray only); alpha_1 is the
    largest alpha at which the regularised branch is well posed, the one
    whose slope is continuous (muIFriction). A value out of range stops at
    read time with a one-line FatalIOError naming the keyword, the value and
    the range.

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
        nuRelaxStall 200;
        writeFields yes;
    }
    \endverbatim

    and in system/controlDict: libs ("libDruckerPragerCapViscosity.so");

    The wall condition bulkFrictionWall (0/U) takes rhoB from these
    coefficients.

    The powder phase of interFoam (constant/transportProperties):
    \verbatim
    phases (powder air);

    powder
    {
        transportModel  DruckerPragerCap;
        DruckerPragerCapCoeffs
        {
            rheology     muI;
            tanPhiBeta   0.8777;
            d0           0;
            cap          no;
            particleSize 1e-3;
            rhoS         2650;
            nuMax        1;
        }
        rho             1550;
    }

    air
    {
        transportModel  Newtonian;
        nu              1.5e-05;
        rho             1.2;
    }

    sigma           0;
    \endverbatim

SourceFiles
    DruckerPragerCap.C

See also
    Foam::peHistory
    Foam::nuRelaxation
    Foam::muIFriction
    Foam::powderPhase
    Foam::bulkFrictionWallFvPatchVectorField

\*---------------------------------------------------------------------------*/

#ifndef DruckerPragerCap_H
#define DruckerPragerCap_H

#include "viscosityModel.H"
#include "dimensionedScalar.H"
#include "volFields.H"
#include "Enum.H"
#include "peHistory.H"
#include "nuRelaxation.H"
#include "muIFriction.H"
#include "powderPhase.H"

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

    //- The friction of the cone: rate-independent or mu(I)
    enum class rheologyType { druckerPrager, muI };

    //- Names of the rheologies
    static const Enum<rheologyType> rheologyTypeNames;


private:

    // Private data

        //- The model as the powder phase of a mixture with air (interFoam)
        powderPhase phase_;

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

        //- Smallest per-cell factor of the adaptive relaxation, (0, nuRelax]
        scalar nuRelaxMin_;

        //- Corrections without a new low of the nu update before the adaptive
        //- relaxation starts (0: from the first)
        label nuRelaxStall_;

        //- Length over which the strain rate is smoothed [m]; 0: local
        scalar lengthScale_;

        //- Write q0, pe and yielded
        bool writeFields_;

        //- Name of the pressure field
        word pName_;

        //- The friction of the cone
        rheologyType rheology_;

        //- mu(I) and its regularisation (rheology muI)
        autoPtr<muIFriction> friction_;

        //- Kinematic viscosity
        volScalarField nu_;

        //- Pressure at steady-state flow, carried with the flow (history)
        autoPtr<peHistory> history_;

        //- Under-relaxation of nu
        autoPtr<nuRelaxation> relaxation_;

        //- Pressure at steady-state flow [Pa] (writeFields, critical and
        //- density states)
        autoPtr<volScalarField> pe_;

        //- Static equivalent shear stress [Pa] (writeFields)
        autoPtr<volScalarField> q0_;

        //- 1 where the material yields (nu below nuMax), else 0 (writeFields)
        autoPtr<volScalarField> yielded_;

        //- Effective pressure [Pa] (writeFields, in a mixture with air)
        autoPtr<volScalarField> pEff_;

        //- Inertial number I and friction mu(I) (writeFields, rheology muI)
        autoPtr<volScalarField> inertialNumber_;
        autoPtr<volScalarField> muI_;


    // Private Member Functions

        //- Read and check the coefficients; FatalIOError on a bad value
        void readCoeffs();

        //- Read and check rhoB, the cone (eqs 3, 6), state, p0 and cap
        void readYieldCoeffs(const dictionary& d);

        //- Read and check the coefficients of the density state (eq 5) and
        //- of the cap (eq 7), each only where it is used
        void readStateCoeffs(const dictionary& d);

        //- Read and check eta, the limits, the relaxation, lengthScale and
        //- the output switches
        void readFlowCoeffs(const dictionary& d);

        //- Read and check the rheology and, for muI, its friction law
        void readRheologyCoeffs(const dictionary& d);

        //- The cap (eq 4) can be reached: cap yes, and p_e is not p
        bool capOn() const
        {
            return cap_ && state_ != stateType::critical;
        }

        //- Pressure in Pa, or zero if the pressure field does not exist yet;
        //- in a mixture with air the effective pressure (powderPhase)
        tmp<volScalarField> pressurePa() const;

        //- p_e [Pa]: the history's, or that of the states critical and density
        tmp<volScalarField> peField(const volScalarField& pPa) const;

        //- q0 from the cone (eqs 3, 6) and the cap (eqs 4, 7) [Pa], the
        //- cone's slope sqrt(3) mu(I) at the floored strain rate gammaDot in
        //- the rheology muI; weighted by the yield fraction in a mixture
        tmp<volScalarField> calcQ0
        (
            const volScalarField& pPa,
            const volScalarField& pe,
            const volScalarField& gammaDot
        ) const;

        //- The strain rate of eq 2 [1/s]: local, or the larger of it and its
        //- smoothing over lengthScale
        tmp<volScalarField> gammaDot() const;

        //- The unrelaxed viscosity; updates the written fields
        tmp<volScalarField> calcNu();

        //- Update the written q0, pe, pEff, inertialNumber and muI
        void writtenFields
        (
            const volScalarField& pPa,
            const volScalarField& q0,
            const volScalarField& pe,
            const volScalarField& gammaDot
        );

        //- A written field of the model, zero, of the given patch types
        //- (calculated where empty)
        autoPtr<volScalarField> newWrittenField
        (
            const word& name,
            const dimensionSet& dims,
            const wordList& patchTypes = wordList()
        ) const;

        //- Allocate the history, the relaxation and the written fields
        void makeFields();

        //- The field name of the current time was written (a restart)
        bool written(const word& name) const;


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

        //- Correct the laminar viscosity: carry p_e on (history), then nu
        //- towards eq 2 with the under-relaxation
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
