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
    Foam::powderPhase

Description
    DruckerPragerCap as the powder phase of a two-phase (VOF) mixture with
    air, as interFoam's incompressibleTwoPhaseMixture builds it: the
    coefficients sit in the phase's sub-dictionary of transportProperties,
    next to phases (powder air), and the mixture viscosity is
    \f[ \mu = \alpha \rho_1 \nu_1 + (1 - \alpha) \rho_2 \nu_2 \f]
    with alpha the powder's volume fraction, nu1 this model's viscosity.

    The model is a phase of a mixture when the dictionary it is built from
    has a parent dictionary with the entry phases. Then:

    - Effective pressure. interFoam's p [Pa] holds the air's hydrostatic
      pressure, p_air = p_ambient + rho_air gh (gh = g & C - ghRef, the
      registered field gh, zero at the height hRef of constant/hRef), which
      pushes on the powder from all sides and does not press the grains
      together. The yield stress takes the effective pressure
      \f[ p' = p - \rho_{ambient}\, gh - p_{ambient} \f]
      which is zero at the free surface when the atmosphere's p_rgh is
      pAmbient (p_rgh = p - rho gh is then pAmbient throughout still air).
      rhoAmbient defaults to the other phase's rho. In a mixture p' is
      floored at pMin (DruckerPragerCap's smallest p_e, 0 by default): where
      the powder meets the air and wherever p' is negative q0 is the
      cohesion d0 + md pMin (+ slope pMin). The negative p' of a nearly rigid
      region is the pressure of the viscous regularisation (nu = nuMax), not
      a tension the grains carry; without the floor it takes the cohesion
      away (q0 = max(d + slope p', 0)), the region yields, and a cohesive
      column below its critical height collapses within 0.1 s.
    - Yield stress only where there is powder. The mixture viscosity gives
      a cell the fraction alpha of the powder's stress; a cell of a little
      powder at rest in air would still reach nuMax and alpha rho1 nuMax may
      be many times the air's viscosity (a stiff skin about the powder,
      where VOF smears alpha over a few cells). The static part q0 is
      therefore multiplied by
      \f[ w = \min(1, \alpha/\alpha_Y) \f]
      (alphaYield alpha_Y): the full yield stress where alpha >= alpha_Y,
      in proportion below, none in air; alpha_Y = 0 (or alphaName none)
      leaves q0 as it is. The plastic viscosity eta and nuMax are unchanged.
    - rhoB defaults to the phase's rho (the density the mixture uses), and
      must equal it where both are given.

    Outside a mixture nothing of this applies unless rhoAmbient or pAmbient
    is given (then gh must exist).

    The wall condition bulkFrictionWall builds the same phase from
    transportProperties and takes p' and w on its faces (the patch
    functions below), so the wall's friction and the powder's yield stress
    see the same effective pressure.

Usage
    Keywords of DruckerPragerCapCoeffs:
    \table
        Property   | Description                                 | Required | Default
        alphaName  | the powder's volume fraction, or none       | no | alpha.PHASE (none outside a mixture)
        alphaYield | alpha_Y of w [-], [0, 1]                    | no | 0.1
        rhoAmbient | density of the surrounding air [kg/m3], >= 0 | no | the other phase's rho (0 outside a mixture)
        pAmbient   | the air's pressure at hRef [Pa]             | no | 0
    \endtable

SourceFiles
    powderPhase.C

\*---------------------------------------------------------------------------*/

#ifndef powderPhase_H
#define powderPhase_H

#include "volFields.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                        Class powderPhase Declaration
\*---------------------------------------------------------------------------*/

class powderPhase
{
    // Private data

        //- The mesh
        const fvMesh& mesh_;

        //- The model is a phase of a two-phase mixture
        bool twoPhase_;

        //- Name of the phase (its sub-dictionary)
        word phaseName_;

        //- rho of the phase [kg/m3] (a mixture's), else 0
        scalar phaseRho_;

        //- rho of the other phase [kg/m3] (a mixture's), else 0
        scalar otherRho_;

        //- Name of the volume fraction field, or none
        word alphaName_;

        //- alpha_Y of the yield fraction w
        scalar alphaYield_;

        //- Density of the surrounding air [kg/m3]
        scalar rhoAmbient_;

        //- The air's pressure at hRef [Pa]
        scalar pAmbient_;


    // Private Member Functions

        //- Subtract rhoAmbient gh + pAmbient from p [Pa]; FatalError without gh
        void subtractAmbient(volScalarField& pPa) const;

        //- The registered field gh; FatalError without it
        const volScalarField& gh() const;

        //- The powder's volume fraction; FatalError without it
        const volScalarField& alpha() const;


public:

    // Constructors

        //- Construct from the dictionary the viscosity model is built from
        //- (a phase's sub-dictionary of transportProperties, or all of it)
        powderPhase(const fvMesh& mesh, const dictionary& viscosityProperties);


    // Member Functions

        //- Read and check the keywords; FatalIOError on a bad value
        void read(const dictionary& coeffs);

        //- The model is a phase of a two-phase mixture
        bool twoPhase() const
        {
            return twoPhase_;
        }

        //- rho of the phase [kg/m3] (a mixture's)
        scalar phaseRho() const
        {
            return phaseRho_;
        }

        //- The pressure is corrected by the air's (rhoAmbient or pAmbient)
        bool correctsPressure() const
        {
            return rhoAmbient_ > 0 || pAmbient_ != 0;
        }

        //- q0 is weighted by the volume fraction
        bool weighted() const
        {
            return alphaName_ != "none" && alphaYield_ > 0;
        }

        //- Subtract the air's pressure rhoAmbient gh + pAmbient from p [Pa];
        //- in a mixture floor it at pMin [Pa]
        void effectivePressure(volScalarField& pPa, const scalar pMin) const;

        //- The yield fraction w of the cells and faces
        tmp<volScalarField> yieldFraction() const;

        //- The effective pressure p - rhoAmbient gh - pAmbient [Pa] on the
        //- faces of patch patchi from their p [Pa], not floored
        tmp<scalarField> effectivePressure
        (
            const label patchi,
            const scalarField& pPa
        ) const;

        //- The yield fraction w on the faces of patch patchi (1 unless
        //- weighted)
        tmp<scalarField> yieldFraction(const label patchi) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
