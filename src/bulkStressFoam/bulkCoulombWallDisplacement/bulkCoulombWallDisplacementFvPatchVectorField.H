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
    Foam::bulkCoulombWallDisplacementFvPatchVectorField

Group
    grpWallBoundaryConditions

Description
    A rigid wall with Coulomb friction and adhesion (the wall yield locus of
    EN 1991-4) for the displacement D of bulkStressFoam: no displacement
    through the wall, and along it

    \f[
        |\tau| \le \tau_w = \mu_w \max(\sigma_n, 0) + a_w
    \f]

    with sigma_n = -n.sigma.n the wall normal stress (compressive positive).
    Where the wall slips, the traction is tau_w against the slip; where
    |tau| < tau_w the material sticks. Friction acts on the slip of the
    current load step (the face's tangential displacement from where it
    was at the step's start), so a face that slid in an earlier step and
    sticks now stays where it was.

    Each update decides per face, from the traction tau of the current
    stress: the face displacement b at which the traction would vanish is
    estimated with the implicit stiffness impK of the solver (b = D_w -
    tau/(impK delta), delta the patch deltaCoeffs); if b lies within
    a = tau_w/(impK delta) of the step's start D_0 the face sticks (fixed
    value D_0, implicit), else it slides to b + a (D_0 - b)/|D_0 - b|, which
    is imposed as a tangential normal gradient (explicit, under-relaxed by
    relax), so the next solve sees the traction tau_w against the slip. At
    convergence the traction is exactly the friction law's; no
    regularisation length enters. The friction feeds back on itself through
    sigma_n: relax 1 oscillated (a column, mu 0.4), 0.7 did not converge on
    the medium paper silo, 0.5 did, 0.3 took 25 % more iterations.

    The normal displacement is zero (directionMixed: valueFraction n n).
    The condition writes the wall normal stress sigmaN [Pa, compressive
    positive] and the traction of the wall on the material [Pa, vector]
    for post-processing.

Usage
    \table
        Property     | Description                          | Required | Default
        mu           | wall friction coefficient tan(phi_w) | yes      |
        adhesion     | wall adhesion a_w [Pa]               | no       | 0
        relax        | under-relaxation of a sliding face   | no       | 0.5
        sigmaName    | stress field (tension positive) [Pa] | no       | sigma
        KName        | implicit stiffness field [Pa]        | no       | impK
    \endtable

    Example in 0/D:
    \verbatim
    wall
    {
        type        bulkCoulombWallDisplacement;
        mu          0.4;
        adhesion    0;
        value       uniform (0 0 0);
    }
    \endverbatim

    mu 0 is a frictionless wall (slip, no tangential traction).

SourceFiles
    bulkCoulombWallDisplacementFvPatchVectorField.C

\*---------------------------------------------------------------------------*/

#ifndef bulkCoulombWallDisplacementFvPatchVectorField_H
#define bulkCoulombWallDisplacementFvPatchVectorField_H

#include "directionMixedFvPatchFields.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
         Class bulkCoulombWallDisplacementFvPatchVectorField Declaration
\*---------------------------------------------------------------------------*/

class bulkCoulombWallDisplacementFvPatchVectorField
:
    public directionMixedFvPatchVectorField
{
    // Private data

        //- Wall friction coefficient tan(phi_w) [-]
        scalar mu_;

        //- Wall adhesion [Pa]
        scalar adhesion_;

        //- Under-relaxation of a sliding face (0, 1]
        scalar relax_;

        //- Name of the stress field
        word sigmaName_;

        //- Name of the implicit stiffness field
        word KName_;

        //- Time index of the last update: one update per iteration
        label curTimeIndex_;

        //- Tangential face displacement at the start of the load step [m]
        vectorField stepValue_;

        //- Traction of the wall on the material, tangential [Pa]
        vectorField traction_;

        //- Wall normal stress, compressive positive [Pa]
        scalarField sigmaN_;

        //- 1 on faces that stick, 0 on faces that slide
        scalarField stick_;


    // Private Member Functions

        //- Check the coefficients; FatalIOError on a bad value
        void check(const dictionary& dict) const;

        //- Tangential part of face vectors
        tmp<vectorField> tangential(const vectorField& v) const;


public:

    //- Runtime type information
    TypeName("bulkCoulombWallDisplacement");


    // Constructors

        //- Construct from patch and internal field
        bulkCoulombWallDisplacementFvPatchVectorField
        (
            const fvPatch&,
            const DimensionedField<vector, volMesh>&
        );

        //- Construct from patch, internal field and dictionary
        bulkCoulombWallDisplacementFvPatchVectorField
        (
            const fvPatch&,
            const DimensionedField<vector, volMesh>&,
            const dictionary&
        );

        //- Construct by mapping onto a new patch
        bulkCoulombWallDisplacementFvPatchVectorField
        (
            const bulkCoulombWallDisplacementFvPatchVectorField&,
            const fvPatch&,
            const DimensionedField<vector, volMesh>&,
            const fvPatchFieldMapper&
        );

        //- Construct as copy
        bulkCoulombWallDisplacementFvPatchVectorField
        (
            const bulkCoulombWallDisplacementFvPatchVectorField&
        );

        //- Construct and return a clone
        virtual tmp<fvPatchVectorField> clone() const
        {
            return tmp<fvPatchVectorField>
            (
                new bulkCoulombWallDisplacementFvPatchVectorField(*this)
            );
        }

        //- Construct as copy setting internal field reference
        bulkCoulombWallDisplacementFvPatchVectorField
        (
            const bulkCoulombWallDisplacementFvPatchVectorField&,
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
                new bulkCoulombWallDisplacementFvPatchVectorField(*this, iF)
            );
        }


    // Member Functions

        //- Wall normal stress, compressive positive [Pa]
        const scalarField& sigmaN() const
        {
            return sigmaN_;
        }

        //- Traction of the wall on the material [Pa]
        const vectorField& traction() const
        {
            return traction_;
        }

        //- Number of faces that stick
        label nStick() const;

        //- A new load step starts: friction acts on the slip from here
        void startStep();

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
