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
    Foam::bulkFrictionWallFvPatchVectorField

Group
    grpWallBoundaryConditions

Description
    A wall with a wall yield locus (Coulomb friction with adhesion) for bulk
    solids: no flow through the wall, and where the material slides the
    tangential traction is

    \f[
        \tau_w = \mu_w \max(\sigma_n, 0) + a_w
    \f]

    against the direction of sliding, with sigma_n = p at the wall (the
    model's normal stress is the isotropic pressure; in a mixture the
    powder's effective pressure, below). The traction is
    regularised for small sliding velocities of the wall face u_w,
    |tau| = tau_w |u_w|/uSlip for |u_w| < uSlip, so a wall that does not
    slide holds the material like a thin viscous layer (stick) and the
    traction never switches sign abruptly.

    The condition sets the normal velocity to zero and the tangential normal
    gradient so that nu_w dU_t/dn = tau/rhoB (kinematic), with nu_w the
    laminar viscosity on the wall faces (field nuName). The face's sliding
    velocity is solved together with the traction across the half cell to
    the wall (the law is linear in each regime), so the condition is
    consistent for any nu_w. Under-relaxed (relax < 1), the traction is
    bounded so that the face's velocity stays between rest and the cell's:
    a face whose nu_w falls by orders in a step would otherwise take the
    old traction over the new nu_w as its velocity gradient. It removes the one-cell wall shear band of a
    no-slip wall (the wall stress does not depend on the cell size) and
    lets the wall be smoother than the powder, as EN 1991-4 wall classes
    D1-D3 are.

    In a two-phase mixture (transportProperties lists phases, interFoam's
    incompressibleTwoPhaseMixture) the powder phase is the one of the
    keyword phase, else the one whose transportModel is DruckerPragerCap,
    and the condition takes the plug-in's powderPhase with that phase's
    DruckerPragerCapCoeffs:

    - sigma_n is the powder's effective pressure
      \f[ p' = p - \rho_{ambient}\, gh - p_{ambient} \f]
      with interFoam's p [Pa], the registered field gh and the coefficients
      rhoAmbient (default the other phase's rho) and pAmbient (default 0):
      the air's hydrostatic pressure does not press the grains on the wall.
    - the traction is weighted by the face's yield fraction
      w = min(1, alpha/alphaYield) (alphaName, alphaYield of the phase):
      the full friction where the face is powder, none where it is air.
    - the kinematic traction is w tau_w/rho_w, with rho_w the faces' value
      of the mixture density rhoName that multiplies interFoam's stress
      term (divDevRhoReff(rho, U), the laplacian of rho nu with nu the
      mixture's "nu"), so the wall's shear stress is w tau_w [Pa] at any
      alpha; rhoB is the phase's rho (a given rhoB must equal it).

Usage
    \table
        Property     | Description                          | Required | Default
        mu           | wall friction coefficient tan(phi_w) | yes      |
        adhesion     | wall adhesion a_w [Pa]               | no       | 0
        rhoB         | bulk density [kg/m3]                 | no       | the model's
        uSlip        | sliding velocity of full friction [m/s] | no    | 1e-4
        relax        | under-relaxation of the traction     | no       | 1
        normalStress | pressure (sigma_n = p) or total      | no       | pressure
        pName        | pressure field                       | no       | p
        nuName       | laminar viscosity field              | no       | nu
        rhoName      | a mixture's density field            | no       | rho
        phase        | a mixture's powder phase             | no       | the DruckerPragerCap one
    \endtable

    Example in 0/U:
    \verbatim
    wall
    {
        type        bulkFrictionWall;
        mu          0.4;
        adhesion    0;
        value       uniform (0 0 0);
    }
    \endverbatim

    Load the library with libs ("libDruckerPragerCapViscosity.so").

    rhoB is that of the viscosity model, the entry rhoB of
    <transportModel>Coeffs in constant/transportProperties (DruckerPragerCap's
    coefficients), unless the condition gives its own; in a mixture it is
    the powder phase's rho.

SourceFiles
    bulkFrictionWallFvPatchVectorField.C

\*---------------------------------------------------------------------------*/

#ifndef bulkFrictionWallFvPatchVectorField_H
#define bulkFrictionWallFvPatchVectorField_H

#include "directionMixedFvPatchFields.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
              Class bulkFrictionWallFvPatchVectorField Declaration
\*---------------------------------------------------------------------------*/

class bulkFrictionWallFvPatchVectorField
:
    public directionMixedFvPatchVectorField
{
    // Private data

        //- Wall friction coefficient tan(phi_w) [-]
        scalar mu_;

        //- Wall adhesion [Pa]
        scalar adhesion_;

        //- Bulk density given in 0/U [kg/m3]; 0: that of the viscosity model
        scalar rhoB_;

        //- Sliding velocity at which the full friction acts [m/s]
        scalar uSlip_;

        //- Under-relaxation of the traction (0, 1]
        scalar relax_;

        //- The friction acts on the whole normal stress (p - 2 nu D_nn), else on p
        bool totalNormalStress_;

        //- Name of the pressure field
        word pName_;

        //- Name of the laminar viscosity field
        word nuName_;

        //- Name of a mixture's density field
        word rhoName_;

        //- The powder phase of a mixture; empty: the DruckerPragerCap one
        word phaseName_;

        //- The traction of the last update, tau/rhoB [m2/s2] (vector)
        vectorField traction_;


    // Private Member Functions

        //- Check the coefficients; FatalIOError on a bad value
        void check(const dictionary& dict) const;

        //- normalStress: total (true) or pressure (false); FatalIOError else
        static bool readNormalStress(const dictionary& dict);

        //- Bulk density [kg/m3]: the given one, else rhoB of the viscosity
        //- model's coefficients in transportProperties
        scalar rhoB() const;

        //- rhoB is given, or transportProperties is there to give it
        bool rhoBKnown() const;

        //- The powder phase's sub-dictionary of transportProperties when
        //- it lists phases (a mixture), else nullptr; FatalError if the
        //- powder phase is not one of them
        const dictionary* mixturePhase() const;

        //- In a mixture: the faces' effective pressure over their density
        //- (sigmaN, kinematic), their density rhoW and yield fraction w
        void mixtureStress
        (
            const dictionary& phaseDict,
            scalarField& sigmaN,
            scalarField& rhoW,
            scalarField& w
        ) const;

        //- Keep the relaxed traction's face velocity between rest and the
        //- cell's tangential velocity Uct (k = nu_w deltaCoeffs)
        void boundTraction(const scalarField& k, const vectorField& Uct);


public:

    //- Runtime type information
    TypeName("bulkFrictionWall");


    // Constructors

        //- Construct from patch and internal field
        bulkFrictionWallFvPatchVectorField
        (
            const fvPatch&,
            const DimensionedField<vector, volMesh>&
        );

        //- Construct from patch, internal field and dictionary
        bulkFrictionWallFvPatchVectorField
        (
            const fvPatch&,
            const DimensionedField<vector, volMesh>&,
            const dictionary&
        );

        //- Construct by mapping onto a new patch
        bulkFrictionWallFvPatchVectorField
        (
            const bulkFrictionWallFvPatchVectorField&,
            const fvPatch&,
            const DimensionedField<vector, volMesh>&,
            const fvPatchFieldMapper&
        );

        //- Construct as copy
        bulkFrictionWallFvPatchVectorField
        (
            const bulkFrictionWallFvPatchVectorField&
        );

        //- Construct and return a clone
        virtual tmp<fvPatchVectorField> clone() const
        {
            return tmp<fvPatchVectorField>
            (
                new bulkFrictionWallFvPatchVectorField(*this)
            );
        }

        //- Construct as copy setting internal field reference
        bulkFrictionWallFvPatchVectorField
        (
            const bulkFrictionWallFvPatchVectorField&,
            const DimensionedField<vector, volMesh>&
        );

        //- Construct and return a clone setting internal field reference
        virtual tmp<fvPatchVectorField> clone
        (
            const DimensionedField<vector, volMesh>& iF
        ) const
        {
            return tmp<fvPatchVectorField>
            (
                new bulkFrictionWallFvPatchVectorField(*this, iF)
            );
        }


    // Member Functions

        //- The traction tau/rhoB on the wall faces [m2/s2]
        const vectorField& traction() const
        {
            return traction_;
        }

        //- Map (and resize as needed) from self given a mapping object
        virtual void autoMap(const fvPatchFieldMapper&);

        //- Reverse map the given fvPatchField onto this fvPatchField
        virtual void rmap(const fvPatchVectorField&, const labelList&);

        //- Update the coefficients associated with the patch field
        virtual void updateCoeffs();

        //- Write
        virtual void write(Ostream&) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
